<scene>
  <description text="A fixed particle moving at its own velocity drags a spring, implicit Euler."/>
  <duration time="1.0"/>
  <integrator type="implicit-euler" dt="0.01"/>
  <particle m="1" px="0" py="0" vx="0.5" vy="0.2" fixed="1"/>
  <particle m="1" px="1" py="0" vx="0" vy="0" fixed="0"/>
  <edge i="0" j="1"/>
  <springforce edge="0" k="800" l0="0.8" b="1"/>
  <simplegravity fx="0" fy="-9.81"/>
</scene>
