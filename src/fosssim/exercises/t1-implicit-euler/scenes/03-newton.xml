<scene>
  <description text="A stiff damped pendulum, implicit Euler (Newton)."/>
  <duration time="1.0"/>
  <integrator type="implicit-euler" dt="0.02"/>
  <particle m="1" px="0" py="0" vx="0" vy="0" fixed="1"/>
  <particle m="1" px="0.8" py="-0.8" vx="1" vy="0" fixed="0"/>
  <particle m="2" px="1.6" py="-0.9" vx="0" vy="0" fixed="0"/>
  <edge i="0" j="1"/>
  <edge i="1" j="2"/>
  <springforce edge="0" k="3000" l0="1" b="4"/>
  <springforce edge="1" k="1000" l0="0.7" b="2"/>
  <simplegravity fx="0" fy="-9.81"/>
</scene>
