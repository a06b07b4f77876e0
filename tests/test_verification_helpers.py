"""The verification chapter's counting helper on small runs (the studies are run by nbval)."""
import numpy as np

from vibrocontact import Contact, Model, integrate
from vibrocontact import verification as V


def test_iteration_histogram_counts_and_events():
    model = Model([[1.0]], [[1.0]])
    pair = Contact(tangent=[1.0], friction=0.1, normal_force=1.0)
    res = integrate(model, [pair], [1.0], [0.0], 8.0, 0.02)
    counts = V.iteration_histogram({"oscillator": res}, largest=4)["oscillator"]
    steps = res.t.size - 1
    assert sum(counts[k] for k in (1, 2, 3, 4)) == steps
    assert counts["extra at a change"] <= counts["state changes"]
    assert counts["extra at a change"] <= counts[2] + counts[3] + counts[4]
    # two turning points and the stop in 8 time units from x0 = 1, F/k = 0.1
    assert counts["state changes"] >= 2


def test_iteration_histogram_lumps_the_tail():
    class Fake:
        iterations = np.array([0, 1, 5, 7, 2])
        state = np.zeros((5, 1), int)
        slip_sign = np.ones((5, 1), int)
    counts = V.iteration_histogram({"f": Fake()}, largest=3)["f"]
    assert counts[1] == 1 and counts[2] == 1 and counts[3] == 2
