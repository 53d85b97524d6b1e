"""Option fields that take a count or a number refuse bools and take numpy's numbers
(``bifurc._checks``): ``isinstance(True, int)`` holds, so ``ContinuationOptions(max_points=True)``
ran one point; ``isinstance(np.int64(5), int)`` does not, so ``NewtonOptions(max_iter=np.int64(5))``
was refused."""
import numpy as np
import pytest

from bifurc._checks import is_integer, is_real
from bifurc.continuation import ContinuationOptions
from bifurc.continuation.checkpoint import CheckpointOptions
from bifurc.newton import NewtonOptions
from bifurc.periodic.segments import SegmentPolicy
from bifurc.periodic.shooting import MultipleShooting, ShootingOptions
from bifurc.rotation.tongues import TongueOptions
from bifurc.scan.classify import ClassifyOptions
from bifurc.scan.lyapunov import LyapunovOptions


def test_the_kinds():
    assert is_integer(3) and is_integer(np.int64(3)) and is_integer(np.uint8(3))
    assert not any(is_integer(v) for v in (True, False, np.bool_(True), 3.0, np.float64(3), "3", None))
    assert is_real(3) and is_real(2.5) and is_real(np.float32(2.5)) and is_real(np.int16(2)) and is_real(np.inf)
    assert not any(is_real(v) for v in (True, np.bool_(False), "2.5", None, 1j))


CASES = [(ContinuationOptions, "max_points"), (ContinuationOptions, "easy_iterations"),
         (ContinuationOptions, "corrector_halvings"), (NewtonOptions, "max_iter"), (NewtonOptions, "max_halvings"),
         (MultipleShooting, "segments"), (ShootingOptions, "floquet_segments"), (SegmentPolicy, "max_segments"), (SegmentPolicy, "retries"),
         (TongueOptions, "max_points"), (TongueOptions, "past_cusp"), (ClassifyOptions, "max_q"),
         (LyapunovOptions, "k")]


@pytest.mark.parametrize("cls, field", CASES)
def test_a_bool_is_not_a_count(cls, field):
    with pytest.raises(ValueError, match=f"{field} = True"):
        cls(**{field: True})


@pytest.mark.parametrize("cls, field", CASES)
def test_a_numpy_integer_is_one(cls, field):
    assert getattr(cls(**{field: np.int64(5)}), field) == 5


def test_checkpoint_every_and_a_real_field():
    with pytest.raises(ValueError, match="every = True"):
        CheckpointOptions("x.ckpt", every=True)
    assert CheckpointOptions("x.ckpt", every=np.int32(3)).every == 3
    with pytest.raises(ValueError, match="ds = True"):
        ContinuationOptions(ds=True)
    assert ContinuationOptions(ds=np.float64(0.02), ds_max=0.1).ds == 0.02
