<scene>
  <description text="A fixed particle keeps its velocity and feels no gravity; its neighbour falls."/>
  <duration time="1.0"/>
  <integrator type="explicit-euler" dt="0.01"/>
  <particle m="1" px="0" py="0" vx="0.5" vy="0.25" fixed="1"/>
  <particle m="2" px="1" py="0" vx="0" vy="0" fixed="0"/>
  <simplegravity fx="0" fy="-9.81"/>
</scene>
