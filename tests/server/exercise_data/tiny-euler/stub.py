import fosssim


@fosssim.register_integrator("explicit-euler")
def explicit_euler(system, x, v, dt):
    F = system.force(x, v)
    x_new = x + dt * v
    v_new = v  # the velocity update is missing
    return x_new, v_new
