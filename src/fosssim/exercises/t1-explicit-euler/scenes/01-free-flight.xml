<scene>
  <description text="Three particles drifting, no force."/>
  <duration time="1.0"/>
  <integrator type="explicit-euler" dt="0.01"/>
  <particle m="1" px="0" py="0" vx="1" vy="0.5" fixed="0"/>
  <particle m="2" px="1" py="1" vx="-0.3" vy="0.2" fixed="0"/>
  <particle m="0.5" px="-1" py="0.5" vx="0" vy="-0.7" fixed="0"/>
</scene>
