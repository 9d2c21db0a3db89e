# The pytest tests of `import unshake` compare it with the command-line tool, whose path ctest
# passes as --unshake-binary; the demo's files are found from this file's place in the tree.
import pathlib
import subprocess

import pytest

DEMO = pathlib.Path(__file__).resolve().parents[2] / "demo"
MOTION = ["--imu", str(DEMO / "hero6.raw"), "--camera", str(DEMO / "camera.json"),
          "--exposure-start", "0.2", "--exposure", "0.1"]


def pytest_addoption(parser):
    parser.addoption("--unshake-binary", required=True, help="the unshake command-line tool")


@pytest.fixture(scope="session")
def cli(request):
    binary = request.config.getoption("--unshake-binary")

    def run(*args):
        done = subprocess.run([binary, *map(str, args)], capture_output=True, text=True)
        assert done.returncode == 0, done.stderr
        return done.stdout
    return run


@pytest.fixture(scope="session")
def blurred(cli, tmp_path_factory):
    """The demo photo blurred by the demo's GoPro log, as demo/run.sh makes it."""
    path = tmp_path_factory.mktemp("demo") / "blurred.png"
    cli("simulate", DEMO / "coffee.png", "-o", path, *MOTION, "--noise", "0.002", "--seed", "1")
    return path
