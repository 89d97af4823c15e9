"""Figures and animation are made, from the run's own data."""

import pytest

import pogo
from pogo.animate import animate
from pogo.plot import plot_path, plot_state, stance_intervals


@pytest.fixture(scope="module")
def result():
    return pogo.simulate(pogo.Pogo(200, 0.5, 0.3), pogo.State(0, 3.5, 0.5, 0, 1.9), t_max=0.6)


def test_state_figure(result, tmp_path):
    figure = plot_state(result, tmp_path / "state.png")
    assert len(figure.axes) == 5
    assert (tmp_path / "state.png").stat().st_size > 10_000
    assert len(stance_intervals(result)) == len(result.events_of("touchdown"))


def test_path_figure_draws_a_leg_at_each_contact(result, tmp_path):
    figure = plot_path(result, tmp_path / "path.svg")
    contacts = len(result.events_of("touchdown")) + len(result.events_of("liftoff"))
    assert len(figure.axes[0].lines) >= contacts + 2
    assert (tmp_path / "path.svg").read_text().startswith("<?xml")


def test_plots_need_a_trajectory():
    bare = pogo.simulate(pogo.Pogo(200, 0.5, 0.3), pogo.State(0, 3.5, 0.5, 0, 1.9), t_max=0.1,
                         output_step=None)
    with pytest.raises(ValueError, match="trajectory"):
        plot_state(bare)


def test_gif_animation(result, tmp_path):
    path = animate(result, tmp_path / "hop.gif", fps=10, speed=1.0)
    assert path.read_bytes()[:6] in (b"GIF89a", b"GIF87a")
    with pytest.raises(ValueError, match="gif"):
        animate(result, tmp_path / "hop.avi")
