"""Restart files (venosus.io.checkpoint): a round trip, and the refusals of a missing checkpoint and of
one written with other settings (one line naming the flag and the settings that differ)."""

import pytest

from venosus.errors import InputError
from venosus.io import checkpoint


class _Comm:
    """A one-rank communicator (what the module uses of mpi4py's)."""

    rank, size = 0, 1

    def Barrier(self):
        pass


def test_round_trip(tmp_path):
    comm = _Comm()
    state = {"x": [1.0, 2.0], "n": 3}
    f = checkpoint.write(tmp_path, comm, {"dt": 0.005}, state)
    assert f == tmp_path / "checkpoint" / "rank0of1.pkl" and not f.with_suffix(".tmp").exists()
    assert checkpoint.read(tmp_path, comm, {"dt": 0.005}) == state


def test_missing_and_other_settings_are_refused(tmp_path):
    comm = _Comm()
    with pytest.raises(InputError, match=r"--resume: .*rank0of1.pkl does not exist"):
        checkpoint.read(tmp_path, comm, {})
    checkpoint.write(tmp_path, comm, {"dt": 0.005, "case": 2}, {})
    with pytest.raises(InputError, match=r"other settings \(different: dt\)"):
        checkpoint.read(tmp_path, comm, {"dt": 0.0025, "case": 2})
