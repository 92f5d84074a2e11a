<scene>
  <description text="A chain of damped springs swinging from a fixed particle."/>
  <duration time="1.0"/>
  <integrator type="symplectic-euler" dt="0.005"/>
  <particle m="1" px="0" py="0" vx="0" vy="0" fixed="1"/>
  <particle m="1" px="0.5" py="0" vx="0" vy="0" fixed="0"/>
  <particle m="0.5" px="1.0" py="0.1" vx="0" vy="0" fixed="0"/>
  <particle m="2" px="1.5" py="0" vx="0" vy="1" fixed="0"/>
  <edge i="0" j="1"/>
  <edge i="1" j="2"/>
  <edge i="2" j="3"/>
  <springforce edge="0" k="100" l0="0.5" b="2"/>
  <springforce edge="1" k="80" l0="0.5" b="1.5"/>
  <springforce edge="2" k="120" l0="0.4" b="3"/>
  <simplegravity fx="0" fy="-9.81"/>
</scene>
