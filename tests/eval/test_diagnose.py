"""lfd_sim.eval.diagnose (``lfd-sim replay STATES --diagnose``) on the run-up of a real blow-up.

``data/wall_cup_spin_states.npz`` is 9.00-9.35 s of the one hard pick-place trial of the suite that
ended ``diverged`` (pick-place-wall, no-dtw, set 0 trial 0, seed 0: "diverged at t = 9.592 s"), cut from
the states file its report writes::

    lfd-sim evaluate --task pick-place-wall --condition hard --methods no-dtw --trials 4 --only-trial 0 --out run
    # run/report/no-dtw_trial000.npz; the excerpt: its states 900-935 (lfd_sim.sim.states.save_states)

The cup, thrown off the table, spins up in free flight (no contact) under the scene's implicitfast and
strikes the floor at 386 rad/s; from the same saved state implicit, RK4 and Euler keep it under 26 rad/s.
The scene has since taken ``implicit`` (``lfd_sim/tasks/pick_place/cup_coaster.xml``); the excerpt's
``info["physics"]`` (added to it afterwards, as the trial ran: implicitfast, 2 ms) makes the replay step as
the trial did.
The excerpt keeps no per-step inputs (files of that time did not): its re-simulations hold each sample's
control; the last test records a fresh trial, which has them, and replays it bit for bit.
"""

from pathlib import Path

import numpy as np
import pytest

from lfd_sim.core.cli import CliError
from lfd_sim.core.errors import InputError, StatesFileError

DATA = Path(__file__).resolve().parents[1] / "data" / "wall_cup_spin_states.npz"


@pytest.fixture(scope="module")
def dx():
    from lfd_sim.eval.diagnose import diagnose

    return diagnose(DATA)


def test_the_onset_is_the_cups_spin_up_in_free_flight(dx):
    assert dx.integrator == "implicitfast" and dx.body == "cup"
    assert dx.time[dx.onset] == pytest.approx(9.27) and dx.spin[dx.onset] > 300
    run_up = slice(dx.onset - 10, dx.onset - 1)  # 9.17-9.25 s: in the air, spinning ever faster
    assert all(dx.ncon[run_up] == 0) and dx.spin[dx.onset - 5] > dx.spin[dx.onset - 10] * 1.3


def test_only_implicitfast_grows_the_spin_from_the_same_state(dx):
    runs = {r.integrator: r for r in dx.runs}
    assert set(runs) == {"implicitfast", "implicit", "RK4", "Euler"}
    assert runs["implicitfast"].peak_spin > 300
    assert all(runs[name].peak_spin < 30 and runs[name].nonfinite_time is None for name in ("implicit", "RK4", "Euler"))


def test_the_command_prints_the_table_and_refuses_bad_input(capsys, tmp_path):
    from lfd_sim.commands.replay import main

    assert main([str(DATA), "--diagnose", "--integrators", "implicitfast", "implicit"]) == 0
    out = capsys.readouterr().out
    assert "onset at t = 9.27 s: cup spins 386.4 rad/s" in out
    assert "9.26           cup      60.8   18   12.20  floor/cup" in out  # the deepest contact's pair: it struck the floor
    assert "| implicitfast (the trial's) | 386.4 |" in out and "| implicit | " in out and "RK4" not in out
    with pytest.raises(InputError, match=r"integrator 'verlet': expected one of \['implicitfast', 'implicit'"):
        main([str(DATA), "--diagnose", "--integrators", "verlet"])
    with pytest.raises(CliError, match="--integrators goes with --diagnose"):
        main([str(DATA), "--integrators", "RK4"])
    with pytest.raises(StatesFileError, match="no such file"):
        main([str(tmp_path / "none.npz"), "--diagnose"])


@pytest.mark.filterwarnings("ignore:only 2 demonstrations")
def test_a_fresh_trials_steps_replay_bit_for_bit_under_its_own_integrator(tmp_path, recorded):
    """A states file written now keeps every physics step's inputs: the trial's integrator, from a saved
    state, steps on to the same saved states bit for bit, which the diagnosis checks and says."""
    from lfd_sim import tasks
    from lfd_sim.eval.diagnose import diagnose, report
    from lfd_sim.eval.trials import TrialSpec, record_trial_states
    from lfd_sim.data.demofile import load_demonstrations
    from lfd_sim.sim.states import load_states, physics_info

    demos = recorded("pick-place", 2, 2)
    condition = tasks.get("pick-place").conditions(1, 2, load_demonstrations(demos))[0]
    spec = TrialSpec(task="pick-place", method="full", trial=0, seed=2, condition=condition, demos_path=str(demos))
    record_trial_states(spec, tmp_path / "t.npz")
    saved = load_states(tmp_path / "t.npz")
    own = saved.info["physics"]["integrator"]
    assert saved.info["physics"] == physics_info(tasks.get("pick-place").model())
    assert saved.sample_step[0] == 0 and set(np.diff(saved.sample_step)) == {5}  # 500 Hz steps, 100 Hz samples
    assert saved.inputs.ndim == 2 and len(saved.inputs) >= saved.sample_step[-1]  # (steps after the last sample)
    other = "RK4"  # not the trial's: re-simulated, not checked against the saved states
    dx = diagnose(tmp_path / "t.npz", integrators=(own, other))
    assert dx.step_exact and dx.integrator == own
    runs = {r.integrator: r for r in dx.runs}
    assert runs[own].reproduced is True and runs[other].reproduced is None
    assert "reproduces every saved state of the window bit for bit" in report(dx)
