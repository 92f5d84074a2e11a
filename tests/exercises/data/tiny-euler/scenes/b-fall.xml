<scene>
  <duration time="0.2"/>
  <integrator type="explicit-euler" dt="0.01"/>
  <particle m="2" px="0" py="0" vx="1" vy="2" fixed="0"/>
  <simplegravity fx="0" fy="-9.81"/>
</scene>
