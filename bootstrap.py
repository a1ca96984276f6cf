#!/usr/bin/env python3
"""Set up the project's environment if needed, then run the default scenario or the tests.

    python3.11 bootstrap.py demo     # coupled op-shock (config/scenarios/opshock_femto.yaml), every node its own process
    python3.11 bootstrap.py test     # the test suite
    python3.11 bootstrap.py env      # only set up .venv

The environment is a virtualenv in ``.venv`` with the pinned packages of
``requirements.txt`` and this package installed in editable mode. It is rebuilt only
when ``requirements.txt`` or ``setup.py`` change.
"""
import hashlib
import os
import subprocess
import sys
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parent
VENV = ROOT / ".venv"
STAMP = VENV / ".hdd_sim_ros-stamp"
PY = VENV / "bin" / "python"


def _fingerprint():
    digest = hashlib.sha256()
    for name in ("requirements.txt", "setup.py", "setup.cfg"):
        digest.update((ROOT / name).read_bytes())
    return digest.hexdigest()


def ensure_env():
    """Create .venv and install the pinned requirements unless already done."""
    fingerprint = _fingerprint()
    if STAMP.exists() and STAMP.read_text() == fingerprint and PY.exists():
        _link_checkout()
        return
    if sys.version_info[:2] != (3, 11):
        sys.exit(f"bootstrap.py: Python 3.11 is required (ROS 2 Jazzy wheels); this is {sys.version.split()[0]}")
    if not PY.exists():
        print("bootstrap: creating .venv", file=sys.stderr)
        venv.EnvBuilder(with_pip=True).create(VENV)
    pip = [str(PY), "-m", "pip", "install", "--disable-pip-version-check", "-q"]
    print("bootstrap: installing pinned requirements", file=sys.stderr)
    subprocess.run(pip + ["-r", str(ROOT / "requirements.txt")], check=True)
    _link_checkout()
    STAMP.write_text(fingerprint)


def _link_checkout():
    """Put this checkout on the venv's path (a .pth file) and add an ``hdd-sim`` command."""
    site = subprocess.run([str(PY), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                          check=True, capture_output=True, text=True).stdout.strip()
    Path(site, "hdd_sim_ros_checkout.pth").write_text(str(ROOT) + "\n")
    launcher = VENV / "bin" / "hdd-sim"
    text = launcher_text(PY)
    if not launcher.exists() or launcher.read_text() != text:
        launcher.write_text(text)
        launcher.chmod(0o755)


def launcher_text(python) -> str:
    """The ``hdd-sim`` script. The main guard matters: dask's worker processes (``hdd-sim
    critical``, ``hdd-sim stability``) are spawned, and a spawned child re-runs the parent's
    main script as ``__mp_main__``; without the guard it would start the CLI again."""
    return (f"#!{python}\nfrom hdd_sim_ros.cli.main import main\n\n"
            "if __name__ == \"__main__\":\n    raise SystemExit(main())\n")


def main(argv):
    verb = argv[0] if argv else "demo"
    ensure_env()
    env = dict(os.environ)
    if verb == "env":
        return 0
    if verb == "demo":
        cmd = [str(PY), "-m", "hdd_sim_ros.cli.main", "run", str(ROOT / "config/scenarios/opshock_femto.yaml"),
               "--layout", "processes", "--plots"] + argv[1:]
    elif verb == "test":
        cmd = [str(PY), "-m", "pytest", "-q", str(ROOT / "test")] + argv[1:]
    else:
        sys.exit(f"bootstrap.py: unknown verb {verb!r}; use demo, test or env")
    return subprocess.run(cmd, cwd=ROOT, env=env).returncode


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
