<scene>
  <description text="Balls too fast for simple collisions: they would pass through the walls within a step."/>
  <duration time="0.3"/>
  <integrator type="symplectic-euler" dt="0.01"/>
  <collision type="continuous-time" COR="0.8"/>
  <particle m="1" px="0" py="0" vx="40" vy="3" fixed="0" radius="0.05"/>
  <particle m="1" px="0" py="0.5" vx="-25" vy="30" fixed="0" radius="0.08"/>
  <halfplane px="0.3" py="0" nx="-1" ny="0"/>
  <halfplane px="0" py="1" nx="1" ny="-3"/>
</scene>
