<scene>
  <description text="A triangle of elastic springs hanging from one corner, linearized implicit Euler: its step is only as good as the Hessian."/>
  <duration time="1.0"/>
  <integrator type="linearized-implicit-euler" dt="0.01"/>
  <particle m="1" px="0" py="0" vx="0" vy="0" fixed="1"/>
  <particle m="1" px="1" py="0" vx="0" vy="0" fixed="0"/>
  <particle m="0.5" px="0.4" py="-0.8" vx="0.5" vy="0" fixed="0"/>
  <elasticbodyspringforce i1="0" i2="1" alpha="200" l0="1"/>
  <elasticbodyspringforce i1="1" i2="2" alpha="150" l0="0.9"/>
  <elasticbodyspringforce i1="2" i2="0" alpha="100" l0="0.8"/>
  <simplegravity fx="0" fy="-9.81"/>
</scene>
