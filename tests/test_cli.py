"""The ``pogo`` command, run as a user runs it: in a subprocess."""

import json
import subprocess
import sys

import pytest


def pogo_cli(*args, check=False):
    return subprocess.run([sys.executable, "-m", "pogo", *args], capture_output=True, text=True,
                          timeout=300, check=check)


def test_version_and_help():
    import pogo

    out = pogo_cli("--version", check=True)
    assert out.stdout.strip() == f"pogo {pogo.__version__}"
    help_text = pogo_cli("simulate", "--help", check=True).stdout
    for option in ("--stiffness", "--leg-length", "--mass", "--gravity", "--x", "--xdot", "--y",
                   "--ydot", "--theta", "--thetadot", "--state", "--t-max", "--max-hops",
                   "--integrator", "--dt", "--rtol", "--json", "--csv", "--plot", "--path"):
        assert option in help_text
    for unit in ("N/m", "kg", "m/s", "rad", "s"):
        assert unit in help_text
    assert "animate" in pogo_cli("--help", check=True).stdout


def test_default_run_is_the_seed_example_and_explains_its_fall():
    out = pogo_cli("simulate", check=True)
    assert "fell_back" in out.stdout
    assert "touchdown 1" in out.stdout


def test_json_is_one_object_and_nothing_else():
    out = pogo_cli("simulate", "--json", "--xdot", "3.5", "--ydot", "0", "--theta", "1.9",
                   "--t-max", "2", check=True)
    data = json.loads(out.stdout)
    assert data["outcome"] == "survived"
    assert data["hops"] > 5
    assert {"kind", "t", "x", "y", "xdot", "ydot"} <= set(data["events"][0])
    assert data["params"]["stiffness"] == 200.0 and data["state"]["xdot"] == 3.5


def test_state_tuple_and_overrides():
    out = pogo_cli("simulate", "--json", "--state", "200,0.5,0.3,0,3.5,0.5,0,1.9,0", "-k", "250",
                   "--t-max", "1", check=True)
    data = json.loads(out.stdout)
    assert data["params"]["stiffness"] == 250.0 and data["state"]["theta"] == 1.9


def test_fixed_step_reports_timesteps_alive():
    out = pogo_cli("simulate", "--integrator", "euler", "--dt", "1e-4", check=True)
    assert "timesteps alive" in out.stdout


def test_files(tmp_path):
    csv, plot, path = tmp_path / "t.csv", tmp_path / "s.png", tmp_path / "p.png"
    pogo_cli("simulate", "--xdot", "3.5", "--ydot", "0", "--theta", "1.9", "--t-max", "1",
             "--csv", str(csv), "--plot", str(plot), "--path", str(path), check=True)
    assert csv.read_text().startswith("t[s],")
    assert plot.stat().st_size > 10_000 and path.stat().st_size > 10_000
    gif = tmp_path / "a.gif"
    pogo_cli("animate", "--out", str(gif), "--xdot", "3.5", "--ydot", "0", "--theta", "1.9",
             "--t-max", "0.4", "--fps", "10", check=True)
    assert gif.read_bytes()[:3] == b"GIF"


@pytest.mark.parametrize("args,needle", [
    (["-k", "abc"], "--stiffness"),
    (["-k", "-5"], "stiffness"),
    (["--mass", "nan"], "mass"),
    (["--leg-length", "inf"], "leg_length"),
    (["--theta", "3.5"], "theta"),
    (["--theta", "0"], "theta"),
    (["--y", "0.1"], "y"),
    (["--t-max", "0"], "t_max"),
    (["--t-max", "-1"], "t_max"),
    (["--state", "1,2,3"], "--state"),
    (["--state", "200,0.5,0.3,0,a,0.5,0,1.9,0"], "--state"),
    (["--integrator", "verlet"], "--integrator"),
    (["--dt", "0", "--integrator", "euler"], "dt"),
    (["--max-hops", "-2"], "max_hops"),
    (["--bogus"], "--bogus"),
    (["--plot", "/no/such/folder/x.png"], "--plot"),
    (["--plot", "x.bmp"], "--plot"),
    (["--path", "x.docx"], "--path"),
])
def test_bad_input_is_one_line_and_exit_status_2(args, needle):
    out = pogo_cli("simulate", *args)
    assert out.returncode == 2, out.stderr
    assert out.stdout == ""
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1, out.stderr
    assert needle in lines[0]
    assert "Traceback" not in out.stderr


def test_bare_command_shows_help_once():
    out = pogo_cli()
    assert out.returncode == 0
    assert (out.stdout + out.stderr).count("Usage:") == 1
