"""``sph1d animate RESULT.nc``: one GIF frame per output time, the axes held still, bad input refused."""

from __future__ import annotations

import numpy as np
import pytest

import sph1d
from sph1d import animation, cli

pytest.importorskip("matplotlib")
Image = pytest.importorskip("PIL.Image")


@pytest.fixture(scope="module")
def dam(tmp_path_factory):
    path = tmp_path_factory.mktemp("animate") / "dam.nc"
    sph1d.run("dam_break_dry", ["domain.particles=120", "output.time=[1.0, 2.0, 3.0]"], output=path)
    return path


def test_one_frame_per_output_time(dam, capsys):
    assert cli.main(["animate", str(dam), "--fps", "5"]) == 0
    out = dam.with_suffix(".gif")
    assert f"animation written to {out}" in capsys.readouterr().out
    with Image.open(out) as im:
        assert im.format == "GIF" and im.n_frames == 3
        assert im.info["duration"] == 200  # 1000 ms / 5 fps
        first = np.asarray(im.convert("RGB"))
        im.seek(2)
        last = np.asarray(im.convert("RGB"))
    assert first.shape == last.shape and not np.array_equal(first, last)  # the water moved


def test_the_axes_hold_still_across_frames(dam):
    figures = animation.frames(sph1d.open_result(dam))
    assert len(figures) == 3
    for panels in zip(*(f.axes for f in figures), strict=True):
        assert len({ax.get_xlim() for ax in panels}) == 1
        assert len({ax.get_ylim() for ax in panels}) == 1
    # and each frame draws the exact solution on the fine grid, its own time's
    depth = [f.axes[0].get_lines()[0].get_ydata() for f in figures]
    assert all(len(d) == 1000 for d in depth) and not np.array_equal(depth[0], depth[-1])


def test_a_single_output_time_is_refused(tmp_path, capsys):
    one = tmp_path / "one.nc"
    sph1d.run("dam_break_dry", ["domain.particles=60", "output.time=[1.0]"], output=one)
    assert cli.main(["animate", str(one)]) == 2
    err = capsys.readouterr().err
    assert f"{one}: one output time (1 s), so nothing to animate; 'sph1d plot' draws it" in err
    assert not one.with_suffix(".gif").exists()


def test_bad_output_and_rate(dam, tmp_path, capsys):
    assert cli.main(["animate", str(dam), "-o", str(tmp_path / "movie.png")]) == 2
    assert "give a name ending in .gif for an animated GIF (Pillow); .mp4 for" in capsys.readouterr().err
    for bad in ("0", "nan", "fast", "1e3"):
        with pytest.raises(SystemExit) as exc:
            cli.main(["animate", str(dam), "--fps", bad])
        assert exc.value.code == 2
        assert "frames per second, a number from 0.1 to 50" in capsys.readouterr().err
    with pytest.raises(sph1d.errors.ResultError, match="fps = 0"):
        animation.animate(sph1d.open_result(dam), tmp_path / "m.gif", fps=0)


def test_a_study_is_refused(tmp_path):
    from sph1d.convergence import convergence

    study = convergence("couette", [10, 20])
    with pytest.raises(sph1d.errors.ResultError, match="not a run"):
        animation.animate(study, tmp_path / "s.gif")


def test_frame_times_thin_long_runs_evenly():
    assert animation.frame_times(5) == [0, 1, 2, 3, 4]
    picked = animation.frame_times(1000, limit=10)
    assert picked[0] == 0 and picked[-1] == 999 and len(picked) == 10
    default = animation.frame_times(1000)  # the 300 of the user guide and 'sph1d animate --help'
    assert len(default) == 300 and default[0] == 0 and default[-1] == 999


def test_an_mp4_holds_one_frame_per_output_time(dam, tmp_path, capsys):
    import re
    import subprocess

    out = tmp_path / "dam.mp4"
    assert cli.main(["animate", str(dam), "-o", str(out), "--fps", "2"]) == 0
    assert out.read_bytes()[4:8] == b"ftyp"  # an ISO media file
    probe = subprocess.run(
        [animation.ffmpeg_program(), "-i", str(out), "-map", "0:v:0", "-c", "copy", "-f", "null", "-"],
        capture_output=True, text=True, check=True,
    )  # fmt: skip
    assert "Video: h264" in probe.stderr
    assert re.search(r"frame=\s*3\b", probe.stderr)  # three output times, three frames
    assert not list(tmp_path.glob("*.tmp*"))


def test_an_mp4_without_ffmpeg_is_refused_before_drawing(dam, tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(animation, "ffmpeg_program", lambda: None)
    out = tmp_path / "dam.mp4"
    assert cli.main(["animate", str(dam), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "an .mp4 is written by ffmpeg, which is not found" in err and "or write a .gif" in err
    assert not out.exists()
