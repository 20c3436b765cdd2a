"""How many draws a new trial placement takes when it must be new to n demonstrations: the measurement
behind the novelty rule's bound (:data:`lfd_sim.tasks.grasp_empty.scene.NOVELTY_DEMOS`).

    python benchmarks/bench_novelty.py [--sets 1000] [--sizes 4 8 10 20 30]

For each table-top task and set size n: ``--sets`` stand-in demonstration sets, each n placements
drawn from the task's regions (as its teacher draws the placements of its demonstrations), and one
pool of ``--pool`` candidate placements drawn the same way. A set's chance p that one draw is new (each
object at least NOVELTY from where it stood in every one of the n demonstrations) is the share of the
pool that is; a placement takes 1/p draws on average, and exhausts MAX_REDRAWS with probability
(1 - p)^MAX_REDRAWS. Prints a markdown table: the mean and the worst set's draws, and that probability
averaged over the sets. No simulation: seconds to minutes.
"""

from __future__ import annotations

import argparse

import numpy as np

from lfd_sim import tasks
from lfd_sim.tasks.grasp_empty.scene import MAX_REDRAWS, NOVELTY

# The objects each task's placement must keep new (pick-and-place's wall is not one of them).
NEW_TO = {"grasp-empty": ("cup", "trash"), "pick-place": ("cup", "coaster"), "pick-place-wall": ("cup", "coaster"),
          "peg-in-hole": ("peg", "block"), "two-cups": ("cup_a", "cup_b", "trash")}


class _NoDemos:
    demos = ()


def drawn_objects(name: str, n: int, seed: int) -> np.ndarray:
    """(n, objects, 2) [m]: where the objects of ``n`` placements drawn from ``name``'s regions stand."""
    task = tasks.get(name)
    conditions = task.conditions(n, seed, _NoDemos())
    return np.array([[task.objects_for(c)[k][:2] for k in NEW_TO[name]] for c in conditions])


def new_share(pool: np.ndarray, demonstrated: np.ndarray) -> float:
    """The share of ``pool`` (P, objects, 2) [m] whose every object lies at least NOVELTY from where it
    stood in each of ``demonstrated`` (n, objects, 2) [m]."""
    dist = np.linalg.norm(pool[:, None] - demonstrated[None], axis=-1)  # (P, n, objects)
    return float(np.mean(np.all(dist >= NOVELTY, axis=(1, 2))))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sets", type=int, default=200, help="stand-in sets per task and size (default 200)")
    parser.add_argument("--sizes", type=int, nargs="+", default=[4, 8, 10, 20, 30], help="set sizes n")
    parser.add_argument("--pool", type=int, default=40_000, help="candidate placements per task (default 40000)")
    args = parser.parse_args()
    print(f"{args.sets} stand-in sets per task and size, a pool of {args.pool} candidates; draws per new "
          f"placement (mean / worst set), and the chance one placement exhausts {MAX_REDRAWS} draws\n")
    print("| task | " + " | ".join(f"n = {n}" for n in args.sizes) + " |")
    print("|---|" + "---|" * len(args.sizes))
    for name in NEW_TO:
        pool = drawn_objects(name, args.pool, seed=1)
        cells = []
        for n in args.sizes:
            shares = np.array([new_share(pool, drawn_objects(name, n, seed=1000 + k)) for k in range(args.sets)])
            draws = 1.0 / np.maximum(shares, 1.0 / args.pool)  # a set with none new in the pool: > pool
            worst = f">{args.pool}" if shares.min() == 0 else f"{draws.max():.0f}"
            cells.append(f"{draws.mean():.1f} / {worst}, {np.mean((1 - shares) ** MAX_REDRAWS):.0e}")
        print(f"| {name} | " + " | ".join(cells) + " |", flush=True)


if __name__ == "__main__":
    main()
