<scene>
  <duration time="0.2"/>
  <integrator type="explicit-euler" dt="0.01"/>
  <particle m="1" px="0" py="0" vx="1" vy="0.5" fixed="0"/>
</scene>
