"""``creds simulate``: run one closed-loop mission (search, detect, replan, quench)."""

from __future__ import annotations

import click
from rich.console import Console
from rich.table import Table

from analysis import registry
from creds.mission import OBSERVABILITY, SHARING, MissionResult, default_planner, simulate
from instances import Instance

from .common import (
    SECONDS,
    SEED,
    FiniteFloat,
    add_log_handler,
    load_instance,
    objective_option,
    prepare_output,
    print_json,
    quiet_progress,
)


@click.command(help="Simulate a mission on INSTANCE (a file or lib:NAME) and print its metrics.")
@click.argument("instance", metavar="INSTANCE")
@click.option("-p", "--planner", default=None,
              help=f"Planner: {', '.join(registry.names())} (default: creds if available, else edf).")
@click.option("--observability", type=click.Choice(OBSERVABILITY), default="partial",
              show_default=True, help="full: every ignited fire is known; partial: sensing + sharing.")
@click.option("--seed", type=SEED, default=0, show_default=True,
              help="Seed of the search (and planner), 0 to 2^31 - 1.")
@objective_option("Objective handed to the planner.")
@click.option("--sharing", type=click.Choice(SHARING), default="none", show_default=True,
              help="Detections under partial observability: none = each UAV knows what it sensed itself (the paper's D_i), graph = flooded at once over the communication graph, hops = relayed one link per tick, bids = also every fire some UAV's route holds (the consensus carries the bids).")
@click.option("--comm-range", type=FiniteFloat(min=0), default=None,
              help="Communication range (m) for sharing; default: every pair linked.")
@click.option("--horizon", type=SECONDS, default=7200.0,
              show_default=True, help="Mission time limit (s).")
@click.option("--dt", type=SECONDS, default=1.0, show_default=True,
              help="Search step (s).")
@click.option("--continue-after-loss", is_flag=True,
              help="Keep going after a fire is lost (the mission still fails).")
@click.option("--time-limit", type=SECONDS, default=None,
              help="Per-replan time limit handed to the planner (exact methods).")
@click.option("--log", "--verbose", "log", is_flag=True,
              help="Log the planner's progress on stderr at every replan (CREDS_SOLVER_LOG=1: "
                   "an exact planner's solver log too); stdout keeps only the output.")
@click.option("--json", "as_json", is_flag=True,
              help="Print one JSON object: metrics at top level, the trace under `trace`.")
@click.option("--no-trace", is_flag=True, help="With --json, leave the trace out.")
@click.option("--plot", type=click.Path(dir_okay=False), default=None,
              help="Write a map of the mission (PNG, SVG or PDF; its folder is created; an existing "
                   "file only with --force).")
@click.option("--animate", type=click.Path(dir_okay=False), default=None,
              help="Write an animation of the mission (GIF, via Pillow).")
@click.option("--frames", type=click.IntRange(min=2, max=10_000), default=120, show_default=True,
              help="Frames of the animation.")
@click.option("--fps", type=click.IntRange(min=1), default=10, show_default=True,
              help="Frames per second of the animation.")
@click.option("--force", is_flag=True, help="Let --plot and --animate replace existing files.")
def command(instance: str, planner: str | None, observability: str, seed: int, objective: str,
            sharing: str, comm_range: float | None, horizon: float, dt: float,
            continue_after_loss: bool, time_limit: float | None, as_json: bool, no_trace: bool,
            plot: str | None, animate: str | None, frames: int, fps: int, force: bool,
            log: bool) -> None:
    name = planner or default_planner()
    try:
        fn = registry.get(name)
    except KeyError as exc:
        raise click.BadParameter(str(exc.args[0]), param_hint="--planner") from None
    if animate is not None and not animate.lower().endswith(".gif"):
        raise click.BadParameter("the animation is written as a GIF: give a .gif path",
                                 param_hint="--animate")
    inst = load_instance(instance)
    prepare_output(plot, "--plot", suffixes=(".png", ".svg", ".pdf"), force=force,
                   inputs=(instance,))
    prepare_output(animate, "--animate", force=force, inputs=(instance,))
    add_log_handler(log)
    res = simulate(inst, fn, observability, seed, objective=objective, sharing=sharing,
                   comm_range=comm_range, horizon=horizon, dt=dt,
                   stop_on_loss=not continue_after_loss, time_limit=time_limit,
                   record_trace=bool(plot or animate or (as_json and not no_trace)))
    if plot or animate:
        import matplotlib

        matplotlib.use("Agg")
        from .display import drawable_instance

        shown = drawable_instance(inst)
    if plot:
        from analysis.plots.plot_instance import save_figure
        from analysis.plots.plot_mission import plot_mission
        from instances import atomic_path

        with atomic_path(plot) as tmp:
            save_figure(plot_mission(shown, res), str(tmp))
    if animate:
        write_animation(shown, res, animate, frames=frames, fps=fps,
                        progress=not quiet_progress(as_json))
    if as_json:
        from creds.mission.loss_anatomy import loss_anatomy

        doc = res.to_dict(inst, trace=not no_trace)
        doc["losses"] = loss_anatomy(res, inst)  # why each lost fire was lost (creds.mission.loss_anatomy)
        print_json(doc)
    else:
        _print(inst, res)


def write_animation(inst: Instance, res: MissionResult, path: str, *, frames: int, fps: int,
                    progress: bool, dpi: int = 80) -> None:
    """Render the mission's GIF into ``path`` (temporary name, then rename), with a progress bar.

    The bar (rich, on stderr) counts the frames rendered; it is shown only
    when ``progress`` (a terminal, no ``--json``).
    """
    import matplotlib.pyplot as plt
    from matplotlib.animation import PillowWriter

    from analysis.plots.animate_mission import animate_mission
    from instances import atomic_path

    anim = animate_mission(inst, res, None, frames=frames, fps=fps)
    fig = anim._fig  # type: ignore[attr-defined]
    with atomic_path(path) as tmp, _FrameBar(progress, f"rendering {path}") as bar:
        anim.save(str(tmp), writer=PillowWriter(fps=fps), dpi=dpi,
                  progress_callback=bar.update)
    plt.close(fig)


class _FrameBar:
    """A rich progress bar fed by matplotlib's ``progress_callback(i, n)`` (no-op when off)."""

    def __init__(self, enabled: bool, label: str) -> None:
        self.enabled, self.label = enabled, label
        self._progress: object = None
        self._task: object = None

    def __enter__(self) -> _FrameBar:
        if self.enabled:
            from rich.progress import Progress

            self._progress = Progress(console=Console(stderr=True), transient=True)
            self._progress.__enter__()  # type: ignore[attr-defined]
        return self

    def update(self, i: int, n: int) -> None:
        if self._progress is None:
            return
        if self._task is None:
            self._task = self._progress.add_task(self.label, total=n)  # type: ignore[attr-defined]
        self._progress.update(self._task, completed=i + 1)  # type: ignore[attr-defined]

    def __exit__(self, *exc: object) -> None:
        if self._progress is not None:
            self._progress.__exit__(None, None, None)  # type: ignore[attr-defined]


def _print(inst: Instance, res: MissionResult) -> None:
    console = Console()
    outcome = "[green]success[/green]" if res.success else f"[red]failure[/red] ({res.reason})"
    console.print(f"[bold]{inst.name}[/bold]  planner {res.planner}  {res.observability} observability"
                  f"  seed {res.seed}  {outcome}")
    table = Table(show_edge=False)
    for col in ("fire", "uav", "detected (s)", "start (s)", "quenched (s)", "state"):
        table.add_column(col, justify="left" if col in ("fire", "uav") else "right")
    for j, fid in enumerate(inst.fire_ids):
        i = int(res.fire_uav[j])
        state = "lost" if res.fire_lost[j] else ("out" if res.fire_completion[j] <= res.end_time
                                                  else ("quenching" if i >= 0 else "-"))
        table.add_row(fid, inst.uav_ids[i] if i >= 0 else "-", _f(res.fire_detect[j]),
                      _f(res.fire_start[j]), _f(res.fire_completion[j]), state)
    console.print(table)
    m = res.metrics()
    failed = f"  failed {m['failed_fire']} at {m['failed_time']:.1f} s" if m["failed_fire"] else ""
    its = [x for x in m["iterations"] if x is not None]
    conv = [x for x in m["converged"] if x is not None]
    cons = (f"  consensus iterations mean {sum(its) / len(its):.1f}, converged {sum(conv)}/{len(conv)}"
            if its else "")
    console.print(
        f"completion {_f(res.completion_time)} s  end {res.end_time:.1f} s  quench_time "
        f"{res.quench_time:.1f} s  fer {res.fer:.3f}  mitigated {res.mitigated}/{res.n_fires}{failed}")
    console.print(f"replans {res.n_replans}{cons}  distance {res.distance:.0f} m  "
                  f"search {res.search_time:.0f} UAV-s  wall {res.runtime_s:.2f} s")


def _f(x: float) -> str:
    return f"{x:.1f}" if x == x and abs(x) != float("inf") else "-"
