"""The action-chunking methods act and diffusion (LeRobot's own ACT and Diffusion Policy,
:mod:`lfd_sim.methods.lerobot_policies`): the clear error without lerobot (runs everywhere), and, where
lerobot 0.6.1 is installed (``pip install 'lfd_sim[lerobot]'``, Python >= 3.12): the in-memory batches are
LeRobot's own items, and a tiny training run of each policy gives a controller whose actions are finite
(6,), the same for the same seed and different for another, and which plays through an episode; and ACT
on a camera's pictures (act-vision): its image items are LeRobot's too, and its controller has the
environment render them as it plays."""

import importlib.util
import sys
from dataclasses import replace

import numpy as np
import pytest

from lfd_sim import InputError, OptionalDependencyError, methods, tasks
from lfd_sim.data.demofile import load_demonstrations
from lfd_sim.methods import lerobot_policies as lp
from rollouts import controller_actions  # tests/rollouts.py

HAVE_LEROBOT = importlib.util.find_spec("lerobot") is not None and importlib.util.find_spec("torch") is not None
needs_lerobot = pytest.mark.skipif(not HAVE_LEROBOT, reason=(
    "lerobot is not installed (lerobot==0.6.1 needs Python >= 3.12 and torch: pip install 'lfd_sim[lerobot]')"))
# a few dozen gradient steps of tiny networks: seconds, a check of the plumbing and not of learning
TINY_ACT = replace(lp.ACT, dim_model=16, n_heads=2, dim_feedforward=32, n_encoder_layers=1, chunk_size=10,
                   batch_size=8, gradient_steps=24, time_input=False)  # the objects alone (lp.ACT adds the time)
# ACT on 32 x 32 pictures of agentview with the state alone (no time: no environment state at all)
TINY_ACT_VISION = replace(TINY_ACT, cameras=("agentview",), image_size=32, batch_size=4, gradient_steps=4,
                          temporal_ensemble_coeff=None, n_action_steps=5)
TINY_DIFFUSION = replace(lp.DIFFUSION, down_dims=(8, 16), horizon=8, n_action_steps=4, diffusion_step_embed_dim=8,
                         batch_size=8, gradient_steps=24, num_inference_steps=3, warmup_steps=4)


def test_without_lerobot_the_methods_say_which_extra_to_install(monkeypatch, recorded):
    for name in ("lerobot", "lerobot.policies", "lerobot.datasets"):
        monkeypatch.setitem(sys.modules, name, None)  # importing it raises ImportError, as where absent
    for name in ("act", "act-vision", "diffusion"):
        why = methods.get(name).available()
        assert why is not None and "pip install 'lfd_sim[lerobot]'" in why  # the harness skips with this
    demos = load_demonstrations(recorded("figure-eight", 2, 0))
    for learn in (lp.learn_act, lp.learn_act_vision, lp.learn_diffusion):
        with pytest.raises(OptionalDependencyError, match=r"pip install 'lfd_sim\[lerobot\]'"):
            learn(demos, seed=0)


@pytest.fixture(scope="module")
def grasp_empty(recorded):
    return tasks.get("grasp-empty"), load_demonstrations(recorded("grasp-empty", 2, 2))


@pytest.fixture(scope="module")
def figure_eight(recorded):
    return tasks.get("figure-eight"), load_demonstrations(recorded("figure-eight", 2, 0))


@needs_lerobot
def test_the_batches_from_memory_are_lerobots_items(grasp_empty, tmp_path):
    import torch
    from lerobot.datasets import LeRobotDataset, resolve_delta_timestamps

    from lfd_sim.exports.lerobot import export_lerobot

    _, demos = grasp_empty
    folder = export_lerobot(demos, tmp_path / "dataset")
    config = TINY_DIFFUSION.policy_config()  # deltas into the past (n_obs_steps 2) and the future (horizon)
    meta = LeRobotDataset(repo_id=lp.REPO_ID, root=folder).meta
    dataset = LeRobotDataset(repo_id=lp.REPO_ID, root=folder, delta_timestamps=resolve_delta_timestamps(config, meta))
    keys = [lp.STATE, lp.ENV_STATE, lp.ACTION]
    batches = lp.MemoryBatches(dataset, keys, [lp.ENV_STATE], drop_n_last_frames=3)
    n0 = len(demos.demos[0].time)
    for i in (0, 1, n0 - 2, n0, len(dataset) - 1):  # padded at both ends of both episodes
        mine, theirs = batches.item(i), dataset[i]
        for k in keys + [f"{k}_is_pad" for k in keys]:
            assert torch.equal(mine[k], theirs[k]), (i, k)
    assert batches.item(0)[f"{lp.STATE}_is_pad"].tolist() == [True, False]
    assert len(batches.starts) == len(dataset) - 2 * 3  # EpisodeAwareSampler's drop_n_last_frames


def _actions(controller, task, steps=12):
    return controller_actions(controller, task, steps)


@needs_lerobot
@pytest.mark.parametrize("settings, which", [(TINY_ACT, "grasp_empty"), (TINY_DIFFUSION, "figure_eight")],
                         ids=["act-grasp-empty", "diffusion-figure-eight"])
def test_a_tiny_lerobot_run_gives_a_seeded_controller_that_plays(request, settings, which):
    import torch

    from lfd_sim.envs.controller import run_controller

    task, demos = request.getfixturevalue(which)
    before = torch.random.get_rng_state(), torch.get_num_threads(), torch.are_deterministic_algorithms_enabled()
    c = lp.learn_lerobot(demos, settings, seed=0)
    after = torch.random.get_rng_state(), torch.get_num_threads(), torch.are_deterministic_algorithms_enabled()
    assert torch.equal(after[0], before[0]) and after[1:] == before[1:]  # the host's torch untouched
    assert c.info["policy"] == ("act" if isinstance(settings, lp.ACTSettings) else "diffusion")
    assert c.info["gradient_steps"] == settings.gradient_steps and np.isfinite(c.info["last_loss"])
    # grasp-empty's objects are the environment state (and the time, where asked); the figure eight has none,
    # so the time is
    objects = bool(demos.object_names)
    assert c.info["inputs"] == [lp.ENV_STATE] * objects + [lp.TIME] * (settings.time_input or not objects)
    # every input is normalised, the environment state too (LeRobot's default mappings leave a feature of
    # type ENV as it is: metres and seconds into the network), with the policy's own mode
    width = c.policy.config.input_features[lp.ENV_STATE].shape[0]
    raw = {lp.STATE: torch.zeros(6), lp.ENV_STATE: torch.full((width,), 30.0)}  # 30 m, 30 s: far outside the data
    env = c.preprocessor(raw)[lp.ENV_STATE]
    assert not torch.allclose(env, raw[lp.ENV_STATE].reshape(env.shape))
    a = _actions(c, task)
    assert a.shape == (12, 6) and np.all(np.isfinite(a))
    np.testing.assert_array_equal(_actions(c, task), a)  # reset restarts the ensemble, queues and noise
    np.testing.assert_array_equal(_actions(lp.learn_lerobot(demos, settings, seed=0), task), a)
    assert not np.array_equal(_actions(lp.learn_lerobot(demos, settings, seed=1), task), a)
    episode = run_controller(task, c, task.nominal_condition(), demos, steps=30)
    assert episode.steps == 30 and "success" in episode.scored


def test_a_frame_stride_is_a_whole_number_of_control_steps():
    for bad in (0, -2, 2.5):
        with pytest.raises(InputError, match="frame_stride"):
            replace(lp.DIFFUSION, frame_stride=bad)


@needs_lerobot
def test_a_frame_stride_trains_on_frames_that_far_apart_and_holds_each_action(figure_eight):
    task, demos = figure_eight
    stride = 3
    c = lp.learn_lerobot(demos, replace(TINY_DIFFUSION, frame_stride=stride), seed=0)
    assert c.info["frame_stride"] == stride
    # two observed frames 0.03 s apart (LeRobot's own delta timestamps, scaled), actions 0.03 s apart
    a = _actions(c, task)
    for k in range(0, 12, stride):  # one action per frame, held for the steps between
        assert all(np.array_equal(a[k], a[j]) for j in range(k, k + stride))
    assert not all(np.array_equal(a[0], a[k]) for k in range(0, 12, stride))


@needs_lerobot
def test_the_image_batches_from_memory_are_lerobots_items(figure_eight, tmp_path):
    import torch
    from lerobot.datasets import LeRobotDataset

    from lfd_sim.exports.lerobot import export_lerobot

    _, demos = figure_eight
    folder = export_lerobot(demos, tmp_path / "dataset", cameras=("agentview",), image_size=32)
    dataset = LeRobotDataset(repo_id=lp.REPO_ID, root=folder)
    key = lp.IMAGES + "agentview"
    batches = lp.MemoryBatches(dataset, [lp.STATE, key], [])
    assert batches.columns[key].dtype == torch.uint8 and batches.columns[key].shape == (len(dataset), 3, 32, 32)
    for i in (0, 5, len(dataset) - 1):
        mine, theirs = batches.item(i), dataset[i]
        assert mine[key].dtype == torch.float32 and torch.equal(mine[key], theirs[key]), i  # (3, H, W) in [0, 1]


class _Recording:
    """A controller's observations' pictures and actions, as :func:`run_controller` plays it."""

    def __init__(self, controller):
        self.controller, self.cameras, self.image_size = controller, controller.cameras, controller.image_size
        self.shapes, self.actions = [], []

    def reset(self, observation):
        self.controller.reset(observation)

    def act(self, observation):
        self.shapes.append(observation["agentview_image"].shape)
        self.actions.append(self.controller.act(observation))
        return self.actions[-1]


@needs_lerobot
def test_act_on_pictures_plays_through_run_controller_with_the_cameras_rendered(figure_eight):
    from lfd_sim.envs.controller import run_controller

    task, demos = figure_eight

    def play(c):
        r = _Recording(c)
        episode = run_controller(task, r, task.nominal_condition(), demos, steps=12)
        assert episode.steps == 12 and r.shapes == [(32, 32, 3)] * 12  # rendered at the controller's size
        return np.array(r.actions)

    c = lp.learn_lerobot(demos, TINY_ACT_VISION, seed=0)
    assert c.cameras == ("agentview",) and c.image_size == 32 and c.info["inputs"] == []  # no environment state
    assert set(c.policy.config.input_features) == {lp.STATE, lp.IMAGES + "agentview"}
    a = play(c)
    assert a.shape == (12, 6) and np.all(np.isfinite(a))
    np.testing.assert_array_equal(play(c), a)  # reset restarts the chunk's queue
    np.testing.assert_array_equal(play(lp.learn_lerobot(demos, TINY_ACT_VISION, seed=0)), a)
