<scene>
  <description text="Penalty springs: a ball lands on an edge held by a fixed end and a spring."/>
  <duration time="1.0"/>
  <integrator type="symplectic-euler" dt="0.005"/>
  <collision type="penalty" k="400" thickness="0.02"/>
  <particle m="1" px="-1" py="0" vx="0" vy="0" fixed="1" radius="0.05"/>
  <particle m="1" px="1" py="0" vx="0" vy="0" fixed="0" radius="0.05"/>
  <particle m="1" px="0.4" py="0.4" vx="0" vy="0" fixed="0" radius="0.1"/>
  <edge i="0" j="1" radius="0.05"/>
  <springforce edge="0" k="200" l0="2"/>
  <simplegravity fx="0" fy="-9.81"/>
</scene>
