<scene>
  <description text="Projectiles of different masses under gravity."/>
  <duration time="1.5"/>
  <integrator type="explicit-euler" dt="0.01"/>
  <particle m="1" px="0" py="0" vx="2" vy="4" fixed="0"/>
  <particle m="3" px="0" py="0" vx="1" vy="5" fixed="0"/>
  <particle m="0.25" px="1" py="2" vx="-1" vy="0" fixed="0"/>
  <simplegravity fx="0.5" fy="-9.81"/>
</scene>
