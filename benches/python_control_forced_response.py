"""The reference the speed chapter's comparison (docs/speed.md) is measured against: python-control's
`forced_response` of a discrete linear loop the size of the default scenario's closed loop
(9 states, 5 inputs, 4 outputs, 4063 samples at Te = 0.5 ms).

    python3 -m venv ~/.venvs/pfc && ~/.venvs/pfc/bin/pip install control    # 0.10.2 when measured
    ~/.venvs/pfc/bin/python benches/python_control_forced_response.py

Prints the best and the median wall time of 30 calls. The loop is a fixed, stable, seeded random
system: the cost of `forced_response` depends on the sizes and the number of samples, not on the
values.
"""

import statistics
import time

import control
import numpy as np

STATES, INPUTS, OUTPUTS, SAMPLES, TE_S = 9, 5, 4, 4063, 5e-4


def main() -> None:
    rng = np.random.default_rng(8)
    a = rng.standard_normal((STATES, STATES))
    a *= 0.95 / max(abs(np.linalg.eigvals(a)))
    b = rng.standard_normal((STATES, INPUTS))
    c = rng.standard_normal((OUTPUTS, STATES))
    d = np.zeros((OUTPUTS, INPUTS))
    loop = control.ss(a, b, c, d, TE_S)
    t = np.arange(SAMPLES) * TE_S
    u = rng.standard_normal((INPUTS, SAMPLES))
    times = []
    for _ in range(30):
        start = time.perf_counter()
        control.forced_response(loop, T=t, U=u)
        times.append(time.perf_counter() - start)
    print(
        f"python-control {control.__version__}, numpy {np.__version__}: forced_response of "
        f"{STATES} states, {INPUTS} inputs, {SAMPLES} samples: best {min(times) * 1e3:.2f} ms, "
        f"median {statistics.median(times) * 1e3:.2f} ms"
    )


if __name__ == "__main__":
    main()
