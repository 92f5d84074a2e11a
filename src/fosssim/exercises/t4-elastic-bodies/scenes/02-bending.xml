<scene>
  <description text="A bent rod: springs along it, hinges at its joints with rest angles."/>
  <duration time="1.0"/>
  <integrator type="symplectic-euler" dt="0.002"/>
  <particle m="1" px="0" py="0" vx="0" vy="0" fixed="1"/>
  <particle m="1" px="0.5" py="0" vx="0" vy="0" fixed="1"/>
  <particle m="1" px="1.0" py="0.1" vx="0" vy="0" fixed="0"/>
  <particle m="0.5" px="1.4" py="0.4" vx="0" vy="0" fixed="0"/>
  <elasticbodyspringforce i1="0" i2="1" alpha="100" l0="0.5"/>
  <elasticbodyspringforce i1="1" i2="2" alpha="100" l0="0.5"/>
  <elasticbodyspringforce i1="2" i2="3" alpha="100" l0="0.5"/>
  <elasticbodybendingforce i1="0" i2="1" i3="2" alpha="2" theta0="0.3"/>
  <elasticbodybendingforce i1="1" i2="2" i3="3" alpha="1.5" theta0="-0.2"/>
  <simplegravity fx="0" fy="-9.81"/>
</scene>
