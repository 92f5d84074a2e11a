<scene>
  <duration time="1.0"/>
  <integrator type="explicit-euler" dt="0.05"/>
  <maxsimfreq max="100.0"/>
  <particle m="1.0" px="0.0" py="0.0" vx="0.5" vy="1.0" fixed="0" radius="0.1"/>
  <particle m="2.0" px="1.0" py="0.5" vx="0.0" vy="0.0" fixed="0" radius="0.1"/>
  <edge i="0" j="1" radius="0.02"/>
  <springforce edge="0" k="3.0" l0="1.0"/>
  <simplegravity fx="0.0" fy="-9.81"/>
</scene>
