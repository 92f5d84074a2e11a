<scene>
  <description text="A damped chain, linearized implicit Euler."/>
  <duration time="1.0"/>
  <integrator type="linearized-implicit-euler" dt="0.01"/>
  <particle m="1" px="0" py="0" vx="0" vy="0" fixed="1"/>
  <particle m="1" px="0.6" py="0.1" vx="0" vy="0" fixed="0"/>
  <particle m="0.5" px="1.1" py="0.3" vx="0" vy="0.5" fixed="0"/>
  <edge i="0" j="1"/>
  <edge i="1" j="2"/>
  <springforce edge="0" k="500" l0="0.5" b="5"/>
  <springforce edge="1" k="300" l0="0.5" b="8"/>
  <simplegravity fx="0" fy="-9.81"/>
</scene>
