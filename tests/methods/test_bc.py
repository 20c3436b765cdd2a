"""The behaviour-cloning methods bc and bc-rnn (robomimic's own BC, :mod:`lfd_sim.methods.bc`): the clear
error without robomimic (runs everywhere), the action scaling, and, where robomimic 0.3.0 and torch are
installed (``pip install 'lfd_sim[robomimic]'``), a tiny training run of each on two figure-eight
demonstrations: a controller whose actions are finite, deterministic for a seed and different for another,
played through the harness for one trial."""

import importlib.util
import sys

import numpy as np
import pytest

from lfd_sim import InputError, OptionalDependencyError, methods, tasks
from lfd_sim.methods import bc
from rollouts import controller_actions  # tests/rollouts.py

HAVE_ROBOMIMIC = importlib.util.find_spec("robomimic") is not None and importlib.util.find_spec("torch") is not None
needs_robomimic = pytest.mark.skipif(not HAVE_ROBOMIMIC, reason=(
    "robomimic is not installed (robomimic==0.3.0 needs torch: pip install 'lfd_sim[robomimic]')"))
TINY = 4  # gradient steps of the tiny runs


def test_without_robomimic_the_methods_say_which_extra_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "robomimic", None)  # import robomimic raises ImportError, as where absent
    for name in ("bc", "bc-rnn"):
        why = methods.get(name).available()
        assert why is not None and "pip install 'lfd_sim[robomimic]'" in why  # the harness skips with this
    demos = tasks.get("figure-eight").demonstrations(2, seed=0, workers=1)
    for learn in (bc.learn_bc, bc.learn_bc_rnn):
        with pytest.raises(OptionalDependencyError, match=r"pip install 'lfd_sim\[robomimic\]'"):
            learn(demos, seed=0)


def test_the_budget_scales_with_the_data_within_its_bounds_and_bad_settings_are_named():
    assert bc.BC.steps_for(4 * 1500) == 6_000  # 100 passes of batch 100
    assert bc.BC.steps_for(1500) == bc.BC.min_steps and bc.BC.steps_for(200 * 1500) == bc.BC.max_steps
    assert bc.BC_ROBOMIMIC.steps_for(10) == 200_000  # robomimic's own budget, whatever the data
    with pytest.raises(InputError, match="observations.*expected some of"):
        bc.BCSettings(observations=("joints", "cup_pos"))
    with pytest.raises(InputError, match="min_steps 9.*max_steps 5"):
        bc.BCSettings(min_steps=9, max_steps=5)
    with pytest.raises(InputError, match="joint_noise_rad -0.1"):
        bc.BCSettings(joint_noise_rad=-0.1)


@needs_robomimic
def test_batches_are_drawn_from_memory_padded_past_a_demonstration_and_noisy_only_on_the_inputs_asked():
    import torch

    obs = {"joints": torch.arange(10.0)[:, None].repeat(1, 5), "time": torch.arange(10.0)[:, None]}
    actions = torch.arange(10.0)[:, None].repeat(1, 6)
    ends = torch.tensor([4] * 4 + [10] * 6)  # two demonstrations: frames 0-3 and 4-9
    clean = bc.Batches(obs, actions, ends, 3, {})
    b = clean.draw(64, torch.Generator().manual_seed(0))
    assert b["obs"]["joints"].shape == (64, 3, 5) and b["actions"].shape == (64, 3, 6)
    first = b["obs"]["time"][:, 0, 0]
    expected = torch.minimum(first[:, None] + torch.arange(3.0), torch.where(first < 4, 3.0, 9.0)[:, None])
    assert torch.equal(b["obs"]["time"][:, :, 0], expected)  # a window never crosses into the next demonstration
    assert torch.equal(b["actions"][:, :, 0], expected)
    noisy = bc.Batches(obs, actions, ends, 3, {"joints": torch.full((5,), 0.5)})
    n = noisy.draw(64, torch.Generator().manual_seed(0))
    assert torch.equal(n["obs"]["time"], b["obs"]["time"]) and torch.equal(n["actions"], b["actions"])  # labels clean
    spread = float((n["obs"]["joints"] - b["obs"]["joints"]).std())
    assert 0.4 < spread < 0.6  # the joints' noise, at its standard deviation


def test_action_scaling_maps_the_range_inside_tanh_and_back():
    rng = np.random.default_rng(0)
    actions = [rng.uniform(-3, 6, (50, 6)) for _ in range(2)]
    for a in actions:
        a[:, 5] = 0.03  # a dimension that never moves
    s = bc.action_scaling(actions)
    scaled = s.to_policy(np.vstack(actions))
    assert np.allclose(np.abs(scaled[:, :5]).max(axis=0), bc.ACTION_HEADROOM)
    assert np.all(scaled[:, 5] == 0.0) and s.half_range[5] == pytest.approx(bc.MIN_HALF_RANGE / bc.ACTION_HEADROOM)
    np.testing.assert_allclose(s.to_action(scaled), np.vstack(actions), rtol=0, atol=1e-12)


@pytest.fixture(scope="module")
def figure_eight():
    task = tasks.get("figure-eight")
    return task, task.demonstrations(2, seed=0, workers=1)


def _actions(controller, task, steps=5):
    return controller_actions(controller, task, steps)


@needs_robomimic
@pytest.mark.parametrize("settings", [bc.BC, bc.BC_RNN], ids=["bc", "bc-rnn"])
def test_a_tiny_robomimic_run_gives_a_seeded_controller(figure_eight, settings):
    import torch

    from dataclasses import replace

    task, demos = figure_eight
    tiny = replace(settings, gradient_steps=TINY, steps_per_epoch=2)
    before = torch.random.get_rng_state(), torch.get_num_threads()
    c = bc.learn_robomimic(demos, tiny, seed=0)
    assert torch.equal(torch.random.get_rng_state(), before[0]) and torch.get_num_threads() == before[1]  # host untouched
    assert c.keys == ["joints", "gripper", "time"]  # the figure eight has no objects; no tool pose by default
    assert c.info["algo"] == ("bc-rnn" if settings.rnn else "bc") and c.info["gradient_steps"] == TINY
    a = _actions(c, task)
    assert a.shape == (5, 6) and np.all(np.isfinite(a))
    lo, hi = c.scaling.center - c.scaling.half_range, c.scaling.center + c.scaling.half_range
    assert np.all((a >= lo) & (a <= hi))  # tanh keeps every action inside the scaled range
    np.testing.assert_array_equal(_actions(c, task), a)  # reset clears the state (BC-RNN's hidden state)
    if not settings.rnn:  # the seed carries all the randomness (once for both variants: training costs)
        np.testing.assert_array_equal(_actions(bc.learn_robomimic(demos, tiny, seed=0), task), a)
        assert not np.array_equal(_actions(bc.learn_robomimic(demos, tiny, seed=1), task), a)
    else:  # and the harness plays it as a controller through one trial
        from lfd_sim.eval.trials import play_trial

        record = play_trial(task, c, task.nominal_condition(), demos)
        assert "success" in record and record.get("failure") not in ("controller error", "invalid action")
