"""`python -m gravalign lab` (#33): JupyterLab on 127.0.0.1 with a token, --allow-root only as root,
the practice notebooks written first when the folder is new, and a real server that answers."""

import json
import os
import signal
import socket
import subprocess
import sys
import time
import urllib.request

import pytest

from gravalign.cli import lab_command, main


@pytest.mark.parametrize("root", [True, False])
def test_allow_root_only_as_root_and_only_on_localhost(root):
    argv, env = lab_command("practice", 8890, root=root)
    assert argv[1:4] == ["-m", "jupyter", "lab"] and "--ip=127.0.0.1" in argv and "--port=8890" in argv
    assert ("--allow-root" in argv) is root
    assert not any("token=" in a.lower() for a in argv)  # Jupyter's own random token stays on


@pytest.mark.parametrize("port", [80, 70000, "x"])
def test_bad_port_is_refused_before_anything_is_written(port, capsys, tmp_path):
    try:
        rc = main(["lab", "--folder", str(tmp_path / "new"), "--port", str(port), "--print"])
    except SystemExit as exc:  # argparse's own refusal of a non-integer: one line, exit 2
        rc = exc.code
    err = capsys.readouterr().err
    assert rc == 2 and ("port" in err) and "Traceback" not in err
    assert not (tmp_path / "new").exists()


def test_a_new_folder_gets_the_practice_notebooks_and_a_worked_one_is_left(tmp_path, capsys):
    rc = main(["lab", "--folder", str(tmp_path / "p"), "--print", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert rc == 0 and len(out["wrote"]) >= 5 and all(f.endswith(".ipynb") for f in out["wrote"])
    nb = tmp_path / "p" / "kalman.ipynb"
    nb.write_text(nb.read_text() + " ")  # the student's work
    before = nb.read_bytes()
    rc = main(["lab", "--folder", str(tmp_path / "p"), "--print", "--json"])
    assert rc == 0 and json.loads(capsys.readouterr().out)["wrote"] == [] and nb.read_bytes() == before


def test_the_server_starts_and_answers(tmp_path):
    pytest.importorskip("jupyterlab")
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    env = {**os.environ, "JUPYTER_RUNTIME_DIR": str(tmp_path / "rt"), "BROWSER": "true"}
    p = subprocess.Popen(
        [sys.executable, "-m", "gravalign", "lab", "--folder", str(tmp_path / "p"), "--port", str(port)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
        env=env,
    )
    try:
        status, t0 = None, time.monotonic()
        while status is None and time.monotonic() - t0 < 600:  # a deadline for a hung server, not a speed target
            try:
                status = urllib.request.urlopen(f"http://127.0.0.1:{port}/api", timeout=2).status
            except OSError:
                time.sleep(0.5)
        assert status == 200
    finally:
        os.killpg(p.pid, signal.SIGINT)
        try:
            p.wait(timeout=30)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()
