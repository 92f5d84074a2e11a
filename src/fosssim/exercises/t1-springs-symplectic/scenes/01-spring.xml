<scene>
  <description text="A mass on a spring from a fixed particle, under gravity."/>
  <duration time="1.5"/>
  <integrator type="symplectic-euler" dt="0.01"/>
  <particle m="1" px="0" py="0" vx="0" vy="0" fixed="1"/>
  <particle m="2" px="1.2" py="-0.3" vx="0" vy="0.5" fixed="0"/>
  <edge i="0" j="1"/>
  <springforce edge="0" k="40" l0="1"/>
  <simplegravity fx="0" fy="-2"/>
</scene>
