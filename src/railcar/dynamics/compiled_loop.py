"""The nonlinear loop compiled: its rates and exact Jacobian, and the integrators that run it without a
Python call a step.

The loop is :class:`railcar.evaluation.nonlinear.NonlinearLoop`: the compiled car
(:mod:`railcar.dynamics.kernel`) with, optionally, actuators (``x_a_dot = A_a x_a + B_a u``, their
force ``C_a x_a`` on the wheelsets) and a controller realisation (``x_c_dot = A_c x_c + B_c y``, ``u =
C_c x_c + D_c y``, ``y = C [x; x_a]``), the command clipped at a force limit. Its arrays are one tuple
(``LOOP_*`` positions, built by :meth:`NonlinearLoop.kernel_data`).

The integrators are scipy's own algorithms written out step for step, so that they give scipy's
numbers to rounding (tests compare them with ``scipy.integrate.solve_ivp`` on the numpy rates):

* :func:`rk45`: ``solve_ivp(method="RK45")`` (Dormand-Prince 5(4), its step-size control, its initial
  step, its quartic dense output at the output times), on the whole loop or on the car and its
  actuators with a command held (a sampled controller's zero-order hold);
* :func:`dop853_variational`: ``solve_ivp(method="DOP853")`` on the orbit with its variational equations
  ``Phi_dot = J Phi``, ``psi_dot = J psi + d f / d v`` (:mod:`railcar.evaluation.periodic`), with the
  dense output of the wheelset displacements.

The speed is ``v(t) = v_0`` or the ramp ``max(v_0 - a t, v_floor)``: three numbers ``(v_0, a,
v_floor)``, ``a = 0`` for a constant speed.
"""

from __future__ import annotations

import math

import numpy as np

from .kernel import N_DOF, car_rates, car_rates_and_jacobian, jit

__all__ = ["LOOP_FIELDS", "dop853_variational", "loop_jacobian", "loop_rates", "loop_rates_jacobian_and_speed",
           "rk45"]

#: The loop tuple's fields, in order.
LOOP_FIELDS = ("car", "sizes", "command", "A_a", "B_a", "C_a", "force_input", "A_c", "B_c", "sensor_output",
               "force_limit")
(L_CAR, L_SIZES, L_COMMAND, L_A_A, L_B_A, L_C_A, L_FORCE_INPUT, L_A_C, L_B_C, L_SENSOR,
 L_LIMIT) = range(len(LOOP_FIELDS))
# the sizes: the car's states, the plant's (car and actuators), the loop's, has a controller, has actuators
S_CAR, S_PLANT, S_LOOP, S_CONTROLLER, S_ACTUATOR = range(5)

_NO_TRACK = np.zeros(0)


@jit(inline=True)
def _speed(speed, t):
    """``v(t)`` of the three numbers ``(v_0, a, v_floor)`` (module docstring)."""
    if speed[1] == 0.0:
        return speed[0]
    return max(speed[0] - speed[1] * t, speed[2])


@jit(inline=True)
def _limited(loop, z):
    """The controller's command ``u = [D_c C, C_c] z`` and the limited one, and which channels pass."""
    command_matrix, limit = loop[L_COMMAND], loop[L_LIMIT][0]
    r = command_matrix.shape[0]
    command = np.zeros(r)
    for i in range(r):
        total = 0.0
        for k in range(z.size):
            total += command_matrix[i, k] * z[k]
        command[i] = total
    limited = np.empty(r)
    passing = np.empty(r)
    for i in range(r):
        limited[i] = min(max(command[i], -limit), limit)
        passing[i] = 1.0 if abs(command[i]) < limit else 0.0
    return command, limited, passing


@jit(inline=True)
def _add_plant(loop, z_plant, rates, command):
    """The actuators' force on the car and their own rates (``rates`` of the plant), or the command
    applied directly (numpy reference: :meth:`NonlinearLoop._plant_rates`)."""
    sizes = loop[L_SIZES]
    n_car, n_plant = sizes[S_CAR], sizes[S_PLANT]
    force_input = loop[L_FORCE_INPUT]
    r = force_input.shape[1]
    applied = np.zeros(r)
    if sizes[S_ACTUATOR]:
        A_a, B_a, C_a = loop[L_A_A], loop[L_B_A], loop[L_C_A]
        n_a = n_plant - n_car
        for i in range(r):
            total = 0.0
            for k in range(n_a):
                total += C_a[i, k] * z_plant[n_car + k]
            applied[i] = total
        for i in range(n_a):
            total = 0.0
            for k in range(n_a):
                total += A_a[i, k] * z_plant[n_car + k]
            for k in range(r):
                total += B_a[i, k] * command[k]
            rates[n_car + i] = total
    else:
        applied[:] = command
    for i in range(N_DOF):
        total = 0.0
        for k in range(r):
            total += force_input[i, k] * applied[k]
        rates[N_DOF + i] += total


@jit
def loop_rates(loop, t, z, speed):
    """``z_dot`` of :meth:`NonlinearLoop.rates` (``speed``: the three numbers of the module docstring)."""
    sizes = loop[L_SIZES]
    n_car, n_plant, n = sizes[S_CAR], sizes[S_PLANT], sizes[S_LOOP]
    v = _speed(speed, t)
    car = car_rates(loop[L_CAR], z[:n_car], v, _NO_TRACK)
    if not sizes[S_CONTROLLER]:
        return car
    rates = np.zeros(n)
    rates[:n_car] = car
    _, limited, _ = _limited(loop, z)
    _add_plant(loop, z[:n_plant], rates, limited)
    _controller_rates(loop, z, rates)
    return rates


@jit(inline=True)
def _controller_rates(loop, z, rates):
    sizes = loop[L_SIZES]
    n_plant, n = sizes[S_PLANT], sizes[S_LOOP]
    sensor, A_c, B_c = loop[L_SENSOR], loop[L_A_C], loop[L_B_C]
    measured = np.zeros(sensor.shape[0])
    for i in range(sensor.shape[0]):
        total = 0.0
        for k in range(n_plant):
            total += sensor[i, k] * z[k]
        measured[i] = total
    for i in range(n - n_plant):
        total = 0.0
        for k in range(n - n_plant):
            total += A_c[i, k] * z[n_plant + k]
        controlled = 0.0
        for k in range(measured.size):
            controlled += B_c[i, k] * measured[k]
        rates[n_plant + i] = total + controlled


@jit
def loop_rates_jacobian_and_speed(loop, t, z, speed):
    """:meth:`NonlinearLoop.rates_jacobian_and_speed_derivative` at ``v(t)``: ``z_dot``, ``d z_dot / d z``,
    ``d z_dot / d v``."""
    sizes = loop[L_SIZES]
    n_car, n_plant, n = sizes[S_CAR], sizes[S_PLANT], sizes[S_LOOP]
    v = _speed(speed, t)
    car, car_jacobian, car_speed = car_rates_and_jacobian(loop[L_CAR], z[:n_car], v, _NO_TRACK)
    if not sizes[S_CONTROLLER]:
        return car, car_jacobian, car_speed
    rates = np.zeros(n)
    rates[:n_car] = car
    _, limited, passing = _limited(loop, z)
    _add_plant(loop, z[:n_plant], rates, limited)
    _controller_rates(loop, z, rates)
    jacobian = np.zeros((n, n))
    jacobian[:n_car, :n_car] = car_jacobian
    force_input, command_matrix = loop[L_FORCE_INPUT], loop[L_COMMAND]
    r = force_input.shape[1]
    if sizes[S_ACTUATOR]:
        A_a, B_a, C_a = loop[L_A_A], loop[L_B_A], loop[L_C_A]
        n_a = n_plant - n_car
        for i in range(N_DOF):
            for k in range(n_a):
                total = 0.0
                for j in range(r):
                    total += force_input[i, j] * C_a[j, k]
                jacobian[N_DOF + i, n_car + k] = total
        jacobian[n_car:n_plant, n_car:n_plant] = A_a
        for i in range(n_a):
            for k in range(n):
                total = 0.0
                for j in range(r):
                    total += B_a[i, j] * passing[j] * command_matrix[j, k]
                jacobian[n_car + i, k] += total
    else:
        for i in range(N_DOF):
            for k in range(n):
                total = 0.0
                for j in range(r):
                    total += force_input[i, j] * passing[j] * command_matrix[j, k]
                jacobian[N_DOF + i, k] += total
    sensor, A_c, B_c = loop[L_SENSOR], loop[L_A_C], loop[L_B_C]
    for i in range(n - n_plant):
        for k in range(n_plant):
            total = 0.0
            for j in range(sensor.shape[0]):
                total += B_c[i, j] * sensor[j, k]
            jacobian[n_plant + i, k] = total
        for k in range(n - n_plant):
            jacobian[n_plant + i, n_plant + k] += A_c[i, k]
    speed_derivative = np.zeros(n)
    speed_derivative[:n_car] = car_speed
    return rates, jacobian, speed_derivative


@jit
def loop_jacobian(loop, t, z, speed):
    """``d z_dot / d z`` of :meth:`NonlinearLoop.jacobian`."""
    return loop_rates_jacobian_and_speed(loop, t, z, speed)[1]


@jit
def held_rates(loop, t, z_plant, speed, command):
    """:meth:`NonlinearLoop.held_rates`: the car and its actuators with the limited ``command`` held."""
    sizes = loop[L_SIZES]
    n_car, n_plant = sizes[S_CAR], sizes[S_PLANT]
    rates = np.zeros(n_plant)
    rates[:n_car] = car_rates(loop[L_CAR], z_plant[:n_car], _speed(speed, t), _NO_TRACK)
    _add_plant(loop, z_plant, rates, command)
    return rates


@jit(inline=True)
def _rhs(loop, t, z, speed, held, is_held):
    if is_held:
        return held_rates(loop, t, z, speed, held)
    return loop_rates(loop, t, z, speed)


@jit
def _norm(x):
    """scipy's RMS norm."""
    total = 0.0
    for value in x:
        total += value * value
    return math.sqrt(total) / math.sqrt(x.size)


@jit
def _initial_step(loop, speed, held, is_held, t0, y0, f0, t_bound, max_step, order, rtol, atol):
    """scipy's ``select_initial_step`` (Hairer, Norsett and Wanner, II.4)."""
    interval = abs(t_bound - t0)
    if interval == 0.0:
        return 0.0
    scale = atol + np.abs(y0) * rtol
    d0, d1 = _norm(y0 / scale), _norm(f0 / scale)
    h0 = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
    h0 = min(h0, interval)
    f1 = _rhs(loop, t0 + h0, y0 + h0 * f0, speed, held, is_held)
    d2 = _norm((f1 - f0) / scale) / h0
    h1 = max(1e-06, h0 * 0.001) if d1 <= 1e-15 and d2 <= 1e-15 else (0.01 / max(d1, d2)) ** (1.0 / (order + 1))
    return min(100.0 * h0, h1, interval, max_step)


# Dormand-Prince 5(4): scipy's RK45 tableau, error weights and dense-output matrix.
RK45_C = np.array([0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1])
RK45_A = np.array([[0, 0, 0, 0, 0], [1 / 5, 0, 0, 0, 0], [3 / 40, 9 / 40, 0, 0, 0],
                   [44 / 45, -56 / 15, 32 / 9, 0, 0],
                   [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0],
                   [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656]])
RK45_B = np.array([35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84])
RK45_E = np.array([-71 / 57600, 0, 71 / 16695, -71 / 1920, 17253 / 339200, -22 / 525, 1 / 40])
RK45_P = np.array([
    [1, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
    [0, 0, 0, 0],
    [0, 131558114200 / 32700410799, -68118460800 / 10900136933, 87487479700 / 32700410799],
    [0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
    [0, 127303824393 / 49829197408, -318862633887 / 49829197408, 701980252875 / 199316789632],
    [0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
    [0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423]])
SAFETY, MIN_FACTOR, MAX_FACTOR = 0.9, 0.2, 10.0


@jit(inline=True)
def _next_step(h_abs, error_norm, exponent, rejected):
    """scipy's step control of its explicit Runge-Kutta pairs (``RungeKutta._step_impl``): the next
    step size and whether the step just taken is accepted (its error norm below one; after a
    rejection within the same step it may not grow)."""
    if error_norm < 1.0:
        factor = MAX_FACTOR if error_norm == 0.0 else min(MAX_FACTOR, SAFETY * error_norm ** exponent)
        if rejected:
            factor = min(1.0, factor)
        return h_abs * factor, True
    shrink = SAFETY * error_norm ** exponent
    return h_abs * (MIN_FACTOR if not shrink > MIN_FACTOR else shrink), False


@jit
def rk45(loop, speed, held, is_held, t0, t_bound, y0, t_eval, rtol, atol, max_step, first_step, coefficients):
    """``solve_ivp(rhs, (t0, t_bound), y0, method="RK45", t_eval=..., rtol, atol, max_step, first_step)`` of the
    loop (``is_held``: the plant with the command ``held``). ``t_eval`` empty: no output but the last
    state; ``first_step`` 0: scipy's initial step. Returns ``(states at t_eval, last state, nfev, status)``,
    status 0 on success, -1 when the step fell below scipy's smallest (its failure)."""
    C, A, B, E, P = coefficients
    n = y0.size
    y = y0.copy()
    t = t0
    f = _rhs(loop, t, y, speed, held, is_held)
    nfev = 1
    if first_step > 0.0:
        h_abs = first_step
    else:
        h_abs = _initial_step(loop, speed, held, is_held, t, y, f, t_bound, max_step, 4, rtol, atol)
        nfev += 1
    out = np.empty((t_eval.size, n))
    out_index = 0
    K = np.empty((7, n))
    stage = np.empty(n)
    error = np.empty(n)
    exponent = -1.0 / 5.0
    while t != t_bound:
        min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
        if h_abs > max_step:
            h_abs = max_step
        elif h_abs < min_step:
            h_abs = min_step
        rejected = False
        while True:
            if h_abs < min_step:
                return out, y, nfev, -1
            t_new = t + h_abs
            if t_new - t_bound > 0.0:
                t_new = t_bound
            h = t_new - t
            h_abs = abs(h)
            K[0] = f
            for s in range(1, 6):
                _stage(K, A, s, y, h, stage)
                K[s] = _rhs(loop, t + C[s] * h, stage, speed, held, is_held)
            y_new = np.empty(n)
            _combine(K, B, 6, y_new)
            for i in range(n):
                y_new[i] = y[i] + h * y_new[i]
            f_new = _rhs(loop, t + h, y_new, speed, held, is_held)
            K[6] = f_new
            nfev += 6
            _combine(K, E, 7, error)
            scale = atol + np.maximum(np.abs(y), np.abs(y_new)) * rtol
            error_norm = _norm(error * h / scale)
            h_abs, accepted = _next_step(h_abs, error_norm, exponent, rejected)
            if accepted:
                break
            rejected = True
        y_old, t_old = y, t
        t, y, f = t_new, y_new, f_new
        if out_index < t_eval.size and t_eval[out_index] <= t:
            Q = np.zeros((n, 4))
            for j in range(7):
                for k in range(4):
                    Q[:, k] += K[j] * P[j, k]
            while out_index < t_eval.size and t_eval[out_index] <= t:
                x = (t_eval[out_index] - t_old) / h
                p0 = x
                p1 = p0 * x
                p2 = p1 * x
                p3 = p2 * x
                out[out_index] = h * (Q[:, 0] * p0 + Q[:, 1] * p1 + Q[:, 2] * p2 + Q[:, 3] * p3) + y_old
                out_index += 1
    return out, y, nfev, 0


def rk45_coefficients() -> tuple[np.ndarray, ...]:
    """The tableau :func:`rk45` takes (the arrays, not globals: numba would freeze them into the cache)."""
    return RK45_C, RK45_A, RK45_B, RK45_E, RK45_P


def dop853_coefficients() -> tuple[np.ndarray, ...]:
    """scipy's DOP853 tableau for :func:`dop853_variational`: ``A`` (16 x 16), ``B``, ``C``, ``E3``, ``E5``, ``D``."""
    from scipy.integrate._ivp import dop853_coefficients as d

    return (np.ascontiguousarray(d.A), np.ascontiguousarray(d.B), np.ascontiguousarray(d.C),
            np.ascontiguousarray(d.E3), np.ascontiguousarray(d.E5), np.ascontiguousarray(d.D))


@jit
def _variational_rhs(loop, t, w, speed, n, out):
    """The orbit's rates with its variational equations into ``out``: ``[z_dot; J Phi; J psi + d f / d v]``."""
    z = w[:n]
    phi = w[n:n + n * n].reshape(n, n)
    psi = w[n + n * n:]
    z_dot, jacobian, speed_derivative = loop_rates_jacobian_and_speed(loop, t, z, speed)
    out[:n] = z_dot
    # the first 17 rows of the Jacobian are [0 I 0] (q_dot is the rate of q): their products are copies
    # (exactly the numbers of the full product: ones times a value plus zeros)
    phi_dot = out[n:n + n * n].reshape(n, n)
    phi_dot[:N_DOF] = phi[N_DOF:2 * N_DOF]
    phi_dot[N_DOF:] = np.dot(jacobian[N_DOF:], phi)
    psi_dot = out[n + n * n:]
    psi_dot[:N_DOF] = psi[N_DOF:2 * N_DOF] + speed_derivative[:N_DOF]
    psi_dot[N_DOF:] = np.dot(jacobian[N_DOF:], psi) + speed_derivative[N_DOF:]


@jit
def _combine(K, weights, count, out):
    """``out = sum_j weights[j] K[j]`` over the first ``count`` stages (scipy's ``np.dot(K[:count].T, weights)``),
    stage by stage so that the inner loop runs along contiguous memory."""
    out[:] = 0.0
    for j in range(count):
        weight = weights[j]
        row = K[j]
        for i in range(out.size):
            out[i] += row[i] * weight


@jit
def _stage(K, A, s, y, h, out):
    """``out = y + h sum_j A[s, j] K[j]`` over the stages ``j < s`` (scipy's ``y + np.dot(K[:s].T, a[:s]) * h``)."""
    _combine(K, A[s], s, out)
    for i in range(y.size):
        out[i] = y[i] + out[i] * h


@jit
def dop853_variational(loop, speed, z0, period, t_eval, rtol, atol, rows, coefficients):
    """``solve_ivp`` with DOP853 of :func:`_variational_rhs` from ``[z0; I; 0]`` over ``(0, period)``, as
    :func:`railcar.evaluation.periodic._flow` runs it: the last state (``z``, ``Phi``, ``psi``), the
    components ``rows`` of ``z`` at ``t_eval`` by DOP853's dense output, and the status (0 success, -1
    failure). The dense output of ``z`` needs the three extra stages of ``z`` alone (its rates do not
    involve ``Phi`` or ``psi``), the same numbers as scipy's on the whole state."""
    A, B, C, E3, E5, D = coefficients
    n = z0.size
    size = n + n * n + n
    y = np.zeros(size)
    y[:n] = z0
    for i in range(n):
        y[n + i * n + i] = 1.0
    t = 0.0
    t_bound = period
    f = np.empty(size)
    _variational_rhs(loop, t, y, speed, n, f)
    # scipy's select_initial_step, order 7
    interval = abs(t_bound - t)
    scale = atol + np.abs(y) * rtol
    d0, d1 = _norm(y / scale), _norm(f / scale)
    h0 = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
    h0 = min(h0, interval)
    f1 = np.empty(size)
    _variational_rhs(loop, t + h0, y + h0 * f, speed, n, f1)
    d2 = _norm((f1 - f) / scale) / h0
    h1 = max(1e-06, h0 * 0.001) if d1 <= 1e-15 and d2 <= 1e-15 else (0.01 / max(d1, d2)) ** (1.0 / 8.0)
    h_abs = min(100.0 * h0, h1, interval, np.inf)
    out = np.empty((rows.size, t_eval.size))
    out_index = 0
    K = np.empty((16, size))
    exponent = -1.0 / 8.0
    stage = np.empty(size)
    y_new = np.empty(size)
    err5 = np.empty(size)
    err3 = np.empty(size)
    while t != t_bound:
        min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
        if h_abs < min_step:
            h_abs = min_step
        rejected = False
        while True:
            if h_abs < min_step:
                return y, out, -1
            t_new = t + h_abs
            if t_new - t_bound > 0.0:
                t_new = t_bound
            h = t_new - t
            h_abs = abs(h)
            K[0] = f
            for s in range(1, 12):
                _stage(K, A, s, y, h, stage)
                _variational_rhs(loop, t + C[s] * h, stage, speed, n, K[s])
            _combine(K, B, 12, y_new)
            for i in range(size):
                y_new[i] = y[i] + h * y_new[i]
            _variational_rhs(loop, t + h, y_new, speed, n, K[12])
            _combine(K, E5, 13, err5)
            _combine(K, E3, 13, err3)
            e5 = 0.0
            e3 = 0.0
            for i in range(size):
                scale_i = atol + max(abs(y[i]), abs(y_new[i])) * rtol
                err5[i] = err5[i] / scale_i
                err3[i] = err3[i] / scale_i
                e5 += err5[i] * err5[i]
                e3 += err3[i] * err3[i]
            error_norm = 0.0 if e5 == 0.0 and e3 == 0.0 else abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * size)
            h_abs, accepted = _next_step(h_abs, error_norm, exponent, rejected)
            if accepted:
                break
            rejected = True
        y_old, t_old = y, t
        t, y, f = t_new, y_new, K[12].copy()
        y_new = np.empty(size)  # y now holds the last buffer
        if out_index < t_eval.size and t_eval[out_index] <= t:
            # the extra stages of z alone, then DOP853's interpolant of the rows asked for
            extra = np.empty((16, n))
            for j in range(13):
                extra[j] = K[j, :n]
            for s in range(13, 16):
                dy = np.zeros(n)
                for j in range(s):
                    dy += extra[j] * A[s, j]
                extra[s] = loop_rates(loop, t_old + C[s] * h, y_old[:n] + dy * h, speed)
            F = np.empty((7, rows.size))
            for index in range(rows.size):
                row = rows[index]
                delta = y[row] - y_old[row]
                F[0, index] = delta
                F[1, index] = h * extra[0, row] - delta
                F[2, index] = 2.0 * delta - h * (f[row] + extra[0, row])
                for m in range(4):
                    total_m = 0.0
                    for j in range(16):
                        total_m += D[m, j] * extra[j, row]
                    F[3 + m, index] = h * total_m
            while out_index < t_eval.size and t_eval[out_index] <= t:
                x = (t_eval[out_index] - t_old) / h
                for index in range(rows.size):
                    value = 0.0
                    for i in range(7):
                        value += F[6 - i, index]
                        value *= x if i % 2 == 0 else 1.0 - x
                    out[index, out_index] = value + y_old[rows[index]]
                out_index += 1
    return y, out, 0


@jit
def sampled_run(loop, speed, time, z0, noise, Ad, Bd, H, Cd, Dd, limit, delay, rtol, atol, coefficients):
    """:func:`railcar.evaluation.nonlinear.simulate_nonlinear_sampled` in one call: at each sample the
    controller's step of :class:`railcar.controllers.sampled.DigitalController` (``Cd``, ``Dd`` discretised,
    the command limited to ``limit`` and delayed by ``delay`` samples; the state's step
    ``Ad[S] x + Bd[S] y + H[S] limited`` of its ``steps``, ``S`` the bits of the channels the limit held, 0
    when there is one step only), then :func:`rk45` over the sample period with the command held. Returns
    the plant's states, the commanded and applied forces at each sample, the evaluations, and the index of
    the sample where the integration failed (-1: none) with its status (-1: step too small, -2: a state
    not finite)."""
    sizes = loop[L_SIZES]
    n_car, n_plant = sizes[S_CAR], sizes[S_PLANT]
    count = time.size
    sensor = loop[L_SENSOR]
    r = Cd.shape[0]
    states = np.zeros((count, n_plant))
    commanded = np.zeros((count, r))
    applied = np.zeros((count, r))
    controller = np.zeros(Ad.shape[1])
    pending = np.zeros((max(delay, 1), r))
    head = 0
    z = z0.copy()
    evaluations = 0
    no_output = np.zeros(0)
    C_a = loop[L_C_A]
    for k in range(count):
        states[k] = z
        sensed = np.empty(sensor.shape[0])
        for i in range(sensor.shape[0]):
            total = 0.0
            for j in range(n_plant):
                total += sensor[i, j] * z[j]
            sensed[i] = total + noise[k, i]
        command = np.dot(Cd, controller) + np.dot(Dd, sensed)
        limited = np.empty(r)
        for i in range(r):
            limited[i] = min(max(command[i], -limit), limit)
        held = 0
        if Ad.shape[0] > 1:
            for i in range(r):
                if limited[i] != command[i]:
                    held += 1 << i
        if held:
            controller = np.dot(Ad[held], controller) + np.dot(Bd[held], sensed) + np.dot(H[held], limited)
        else:
            controller = np.dot(Ad[0], controller) + np.dot(Bd[0], sensed)
        if delay:
            u = pending[head].copy()
            pending[head] = limited
            head = (head + 1) % delay
        else:
            u = limited
        commanded[k] = command
        if sizes[S_ACTUATOR]:
            applied[k] = np.dot(C_a, z[n_car:n_plant].copy())
        else:
            applied[k] = u
        if k + 1 == count:
            break
        _, z, used, status = rk45(loop, speed, u, True, time[k], time[k + 1], z, no_output, rtol, atol, np.inf,
                                  time[k + 1] - time[k], coefficients)
        evaluations += used
        if status != 0:
            return states, commanded, applied, evaluations, k, -1
        for value in z:
            if not math.isfinite(value):
                return states, commanded, applied, evaluations, k, -2
    return states, commanded, applied, evaluations, -1, 0
