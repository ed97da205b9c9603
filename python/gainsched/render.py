"""Env.render(): the current episode's trajectories as an RGB image, drawn with matplotlib."""

import numpy as np


def draw_episode(trajectory, experiment, scenario, width=640, height=480):
    """An (height, width, 3) uint8 image: one panel per controlled state with its setpoint, and
    one with the inputs, over the episode's time so far. Raises ImportError without matplotlib."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    controlled = list(experiment.controlled)
    inputs = [u["name"] for u in experiment.plant.inputs]
    time = trajectory.get("time [min]", trajectory.get("step", np.zeros(0)))
    dpi = 100
    figure = Figure(figsize=(width / dpi, height / dpi), dpi=dpi)
    canvas = FigureCanvasAgg(figure)
    axes = figure.subplots(len(controlled) + 1, 1, sharex=True, squeeze=False)[:, 0]
    for ax, name in zip(axes, controlled):
        if name in trajectory:
            ax.plot(time, trajectory[name], label=name)
        if f"{name}_sp" in trajectory:
            ax.plot(time, trajectory[f"{name}_sp"], "--", label=f"{name} setpoint")
        ax.set_ylabel(name)
        ax.legend(loc="best", fontsize="small")
    for name in inputs:
        if name in trajectory:
            axes[-1].plot(time, trajectory[name], label=name)
    axes[-1].set_ylabel("inputs")
    axes[-1].set_xlabel("time [min]" if "time [min]" in trajectory else "step")
    axes[-1].legend(loc="best", fontsize="small")
    axes[0].set_title(f"{experiment.name}: {scenario}, {len(time)} steps")
    figure.tight_layout()
    canvas.draw()
    image = np.asarray(canvas.buffer_rgba())[:, :, :3]
    return np.ascontiguousarray(image)
