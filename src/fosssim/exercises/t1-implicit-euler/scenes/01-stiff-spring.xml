<scene>
  <description text="A stiff undamped spring from a fixed particle, under gravity."/>
  <duration time="1.0"/>
  <integrator type="linearized-implicit-euler" dt="0.01"/>
  <particle m="1" px="0" py="0" vx="0" vy="0" fixed="1"/>
  <particle m="1.5" px="1.1" py="-0.4" vx="0.3" vy="0" fixed="0"/>
  <edge i="0" j="1"/>
  <springforce edge="0" k="2000" l0="1"/>
  <simplegravity fx="0" fy="-9.81"/>
</scene>
