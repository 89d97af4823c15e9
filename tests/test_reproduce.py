"""`pogo reproduce` writes every file of its report, and the report states each claim."""

import subprocess
import sys

import pytest
import xarray as xr

from pogo.reproduce import reproduce


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    return reproduce(tmp_path_factory.mktemp("study"), resolution=6)


def test_every_file_of_the_report_exists(report):
    assert len(report.files) >= 25
    for path in report.files:
        assert path.exists() and path.stat().st_size > 0, path
    markdown = (report.out_dir / "report.md").read_text()
    page = (report.out_dir / "report.html").read_text()
    for section in report.sections:
        for image in section.images:
            assert f"]({image})" in markdown
            assert f'src="{image}"' in page
        for data in section.data:
            assert data in markdown


def test_the_report_sets_each_claim_against_the_findings(report):
    markdown = (report.out_dir / "report.md").read_text()
    assert markdown.count("**Seed's claim:**") == 3
    assert "falls back at its first touchdown" in markdown
    assert "short leg" in markdown and "2 rad" in markdown
    assert "Euler" in markdown
    assert 4.0 < report.running_speed < 7.0


def test_figure_data_are_sweeps(report):
    grid = xr.load_dataset(report.out_dir / "fig45_seed.nc", engine="h5netcdf")
    assert grid["time"].dims == ("leg_length", "stiffness")
    line = xr.load_dataset(report.out_dir / "fig67_running.nc", engine="h5netcdf")
    assert line["distance"].dims == ("theta",)
    euler = xr.load_dataset(report.out_dir / "euler_running.nc", engine="h5netcdf")
    assert "steps" in euler


def test_cli_reproduce(tmp_path):
    out = subprocess.run([sys.executable, "-m", "pogo", "reproduce", "--out", str(tmp_path / "s"),
                          "--resolution", "3"], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "s" / "report.html").exists()
    assert "running speed" in out.stdout
    bad = subprocess.run([sys.executable, "-m", "pogo", "reproduce", "--resolution", "1"],
                         capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and "resolution" in bad.stderr
