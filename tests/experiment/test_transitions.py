import numpy as np
import pytest

from wetgranular.base.errors import InputError
from wetgranular.experiment import (
    detect_jump,
    melting_indicator,
    melting_transition,
    synthetic_melting,
)


def test_detect_jump_simple():
    g = [1, 2, 3, 4, 5, 6]
    v = [1.0, 1.1, 0.9, 5.0, 5.2, 4.9]
    t = detect_jump(g, v)
    assert t.gamma == 3.5
    assert t.uncertainty == 0.5
    assert (t.gamma_below, t.gamma_above) == (3, 4)
    assert t.significant
    assert t.ratio == pytest.approx(5.0 / 1.0)


def test_detect_jump_unsorted_and_gamma_errors():
    g = [6, 1, 4, 3, 5, 2]
    v = [5, 1, 5, 1, 5, 1]
    t = detect_jump(g, v, gamma_err=[0.1, 0, 0.3, 0.4, 0, 0])
    assert t.gamma == 3.5
    assert t.uncertainty == pytest.approx(np.sqrt(0.25 + 0.25 * (0.09 + 0.16)))


def test_flat_is_not_significant(rng):
    t = detect_jump(np.arange(10), 1 + 0.01 * rng.random(10))
    assert not t.significant


@pytest.mark.parametrize(
    ("args", "match"),
    [
        (([1], [1]), "too few"),
        (([1, 2], [1]), "one per step"),
        (([1, 2], [1, 0]), "> 0"),
        (([1, np.nan], [1, 2]), "finite"),
    ],
)
def test_detect_jump_errors(args, match):
    with pytest.raises(InputError, match=match):
        detect_jump(*args)


@pytest.mark.parametrize(("gamma_melt", "seed"), [(6.6, 0), (5.1, 1), (7.9, 2)])
def test_recovers_planted_melting(gamma_melt, seed):
    gammas = np.arange(4.0, 9.01, 0.25)
    stacks = synthetic_melting(gammas, gamma_melt, rng=seed)
    ind, t = melting_transition(stacks, gammas)
    assert ind.shape == gammas.shape
    assert abs(t.gamma - gamma_melt) <= t.uncertainty
    assert t.significant
    assert t.ratio > 3


def test_melting_indicator_static_vs_moving():
    still, moving = synthetic_melting([1.0, 3.0], 2.0, frames=6, rng=4)
    assert melting_indicator(moving) > 3 * melting_indicator(still)
    assert melting_indicator(still, normalize=False) > 0
    # block-wise reading gives the same value
    assert melting_indicator(moving, block=2) == pytest.approx(melting_indicator(moving))


def test_melting_errors():
    with pytest.raises(InputError, match="at least 2"):
        melting_indicator(np.zeros((1, 4, 4)))
    with pytest.raises(InputError, match="black"):
        melting_indicator(np.zeros((3, 4, 4)))
    with pytest.raises(InputError, match="one per stack"):
        melting_transition([np.ones((2, 4, 4))], [1, 2])
