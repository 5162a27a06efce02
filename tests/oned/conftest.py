import pytest

from tests.oned.helpers import bifurcation, build


@pytest.fixture(scope="module")
def bifurcation_run():
    sim = build(bifurcation(401), output_interval=2e-4)
    return sim.run(t_end=0.8)
