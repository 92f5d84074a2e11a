"""An integrator: a function (system, x, v, dt) -> (x_new, v_new), registered by name.

Registered as "explicit-euler" it takes the place of the built-in one in every scene
that names it, and gives the same numbers. ``system.force(x, v)`` is -dU/dx of all
the scene's forces with the rows of fixed particles zeroed; ``system.m`` holds each
particle's mass twice (x and y), so ``F / system.m`` is the acceleration.
"""

import fosssim


@fosssim.register_integrator("explicit-euler")
def explicit_euler(system, x, v, dt):
    F = system.force(x, v)  # 1. forces at the start of the step
    x_new = x + dt * v  # 2. positions move with the old velocity
    v_new = v + dt * (F / system.m)  # 3. velocities follow the old forces
    return x_new, v_new
