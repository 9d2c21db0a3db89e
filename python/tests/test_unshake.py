# `import unshake` against the command-line tool on the demo.
import json
import threading

import numpy as np
import pytest

import unshake
from conftest import DEMO, MOTION


def psnr(a, b):
    return 10 * np.log10(1.0 / np.mean((np.asarray(a, np.float64) - b) ** 2))


def srgb_to_linear(v):  # the standard sRGB curve, in numpy
    return np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4).astype(np.float32)


def linear_to_srgb(v):  # and back, clipped to [0, 1] as a file stores it
    v = np.clip(v, 0, 1)
    return np.where(v <= 0.0031308, v * 12.92, 1.055 * v ** (1 / 2.4) - 0.055).astype(np.float32)


def psnr_vs_file(path, linear):
    """PSNR in sRGB, where the file's 8-bit steps are even: a restore against an 8-bit file of it."""
    return psnr(unshake.read_image(str(path), srgb=True), linear_to_srgb(linear))


def read_field(path):  # docs/kernel_field.md, without unshake
    raw = open(path, "rb").read()
    eol = raw.index(b"\n")
    header = json.loads(raw[:eol])
    return header, np.frombuffer(raw[eol + 1:], dtype="<f4").reshape(header["shape"])


@pytest.fixture(scope="module")
def kernel_csv(cli, tmp_path_factory):
    """The centre tile's kernel of the demo's field, as a CSV for `unshake deconvolve`."""
    folder = tmp_path_factory.mktemp("kernel")
    cli("kernels", *MOTION, "--field", folder / "field.ukf")
    header, kernels = read_field(folder / "field.ukf")
    k = kernels[header["tiles_y"] // 2, header["tiles_x"] // 2]
    np.savetxt(folder / "k.csv", k, delimiter=",", fmt="%.9g")
    return folder / "k.csv", k


def test_deconvolve_matches_the_cli_on_a_linear_numpy_image(cli, blurred, kernel_csv, tmp_path):
    path, k = kernel_csv
    cli("deconvolve", blurred, "--kernel", path, "--method", "gauss", "-o", tmp_path / "cli.png")
    # The sRGB file decoded in numpy (any reader would do): linear light, RGB or BGR alike.
    srgb = unshake.read_image(str(blurred), srgb=True)
    assert np.abs(srgb * 255 - np.round(srgb * 255)).max() < 1e-3  # the file's 8-bit values
    linear = srgb_to_linear(srgb)[:, :, ::-1].copy()  # RGB, as most readers give it
    ours = unshake.deconvolve(linear, k.astype(np.float32), method="gauss")
    assert ours.shape == linear.shape and ours.dtype == np.float32
    assert psnr_vs_file(tmp_path / "cli.png", ours[:, :, ::-1]) >= 45
    assert psnr_vs_file(tmp_path / "cli.png", linear[:, :, ::-1]) < 40  # and it did restore


def test_srgb_flag_decodes_and_encodes(blurred, kernel_csv):
    _, k = kernel_csv
    srgb = unshake.read_image(str(blurred), srgb=True)
    via_flag = unshake.deconvolve(srgb, k, method="wiener", srgb=True)
    linear = unshake.deconvolve(unshake.read_image(str(blurred)), k, method="wiener")
    assert psnr(via_flag, linear_to_srgb(linear)) > 60


def test_deblur_photo_matches_the_cli(cli, blurred, tmp_path):
    cli("photo", blurred, *MOTION, "--method", "gauss", "-o", tmp_path / "cli.png",
        "--report", tmp_path / "cli.json")
    log = unshake.read_imu(str(DEMO / "hero6.raw"))
    camera = unshake.read_camera(str(DEMO / "camera.json"))
    assert camera.width == 600 and log.end_s > 0.3
    image = unshake.read_image(str(blurred))
    out, report = unshake.deblur_photo(image, log, camera, 0.2, 0.1, method="gauss")
    # The same guard decision as the CLI's (gauss rings at the kernels' near-zeros, and the
    # ghost check keeps the input in a region of this photo: "partial").
    cli_report = json.loads((tmp_path / "cli.json").read_text())
    assert report["guard"]["decision"] == cli_report["guard"]["decision"]
    assert report["guard"]["decision"] in ("deblurred", "partial")
    assert report["method"] == "gauss"
    assert psnr_vs_file(tmp_path / "cli.png", out) >= 45
    gray = np.ascontiguousarray(image[:, :, 1])  # H×W in, H×W out
    out_gray, _ = unshake.deblur_photo(gray, log, camera, 0.2, 0.1, method="gauss")
    assert out_gray.shape == gray.shape


def test_kernel_field_is_the_cli_field_file(cli, tmp_path):
    cli("kernels", *MOTION, "--field", tmp_path / "f.ukf")
    header, kernels = read_field(tmp_path / "f.ukf")
    log = unshake.read_imu(str(DEMO / "hero6.raw"))
    camera = unshake.read_camera(str(DEMO / "camera.json"))
    field = unshake.kernel_field(log, camera, 0.2, 0.1)
    assert (field["tiles_x"], field["tiles_y"]) == (header["tiles_x"], header["tiles_y"])
    assert field["tile_centres_px"] == header["tile_centres_px"]
    np.testing.assert_array_equal(field["kernels"], kernels)
    fine = unshake.kernel_field(log, camera, 0.2, 0.1, grid="kernels")
    assert fine["tiles_x"] > field["tiles_x"]


def test_deconvolve_field_matches_the_cli(cli, blurred, tmp_path):
    cli("kernels", *MOTION, "--field", tmp_path / "f.ukf")
    cli("deconvolve", blurred, "--kernel-field", tmp_path / "f.ukf", "--method", "gauss",
        "-o", tmp_path / "cli.png")
    ours = unshake.deconvolve_field(unshake.read_image(str(blurred)), str(tmp_path / "f.ukf"),
                                    method="gauss")
    assert psnr_vs_file(tmp_path / "cli.png", ours) >= 45


def test_the_gil_is_released_while_it_works(blurred):
    log = unshake.read_imu(str(DEMO / "hero6.raw"))
    camera = unshake.read_camera(str(DEMO / "camera.json"))
    image = unshake.read_image(str(blurred))
    ticks, stop = [0], threading.Event()

    def count():
        while not stop.is_set():
            ticks[0] += 1
    counter = threading.Thread(target=count)
    counter.start()
    before = ticks[0]
    unshake.deblur_photo(image, log, camera, 0.2, 0.1, method="gauss")
    during = ticks[0] - before
    stop.set()
    counter.join()
    assert during > 1000  # the counter ran while the photo was deblurred


def test_bad_inputs_raise(blurred):
    image = unshake.read_image(str(blurred))
    with pytest.raises(ValueError, match="odd"):
        unshake.deconvolve(image, np.ones((4, 4), np.float32))
    with pytest.raises(ValueError, match="negative"):
        unshake.deconvolve(image, -np.ones((3, 3), np.float32))
    with pytest.raises(ValueError, match="H×W"):
        unshake.deconvolve(np.zeros((4, 4, 4, 4), np.float32), np.ones((3, 3), np.float32))
    with pytest.raises(OSError, match="missing.csv"):
        unshake.read_imu("missing.csv")
    with pytest.raises(ValueError, match="exposure"):
        unshake.deblur_photo(image, unshake.read_imu(str(DEMO / "hero6.raw")),
                             unshake.read_camera(str(DEMO / "camera.json")), 0.2, -1)
