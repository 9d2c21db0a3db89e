// `import unshake`: the library from Python (docs/python.md). Images are numpy float32 H×W or
// H×W×3 in linear light unless srgb=True; every call releases the GIL while it works.
#include <pybind11/stl.h>

#include <cmath>

#include "numpy_mat.h"
#include "unshake/image/color.h"
#include "unshake/image/image_io.h"
#include "unshake/kernel/kernel_field_io.h"
#include "unshake/pipeline/photo_pipeline.h"
#include "unshake/restore/deconvolve.h"
#include "unshake/sensor/imu_readers.h"
#include "unshake/util/errors.h"

namespace unshake::python {
namespace {

py::object ToPython(const nlohmann::json& json) {
  return py::module_::import("json").attr("loads")(json.dump());
}

// The restore's input in linear light: `view` itself, or its sRGB decoded (without the GIL).
cv::Mat LinearInput(const cv::Mat& view, bool srgb) { return srgb ? SrgbToLinear(view) : view; }

py::array_t<float> Output(cv::Mat linear, bool srgb, int ndim) {
  return ToNumpy(srgb ? LinearToSrgb(linear) : std::move(linear), ndim);
}

cv::Mat Kernel(const FloatArray& kernel) {
  if (kernel.ndim() != 2) throw py::value_error("kernel must be a 2-D float32 array");
  cv::Mat k = ImageView(kernel, "kernel").clone();
  Require(k.rows % 2 == 1 && k.cols % 2 == 1,
          "kernel sizes must be odd (centre pixel ((w-1)/2, (h-1)/2))");
  double lo, hi;
  cv::minMaxLoc(k, &lo, &hi);
  Require(std::isfinite(lo) && std::isfinite(hi) && lo >= 0,
          "kernel values must be finite and not negative");
  const double total = cv::sum(k)[0];
  Require(total > 0, "kernel sums to zero");
  return k / total;
}

DeconvOptions Deconv(const std::string& method, double noise, const std::string& forward_model) {
  DeconvOptions o;
  o.method = ParseDeconvMethod(method);
  o.noise_sigma = noise;
  o.forward_model = ParseForwardModel(forward_model);
  return o;
}

py::array_t<float> PyDeconvolve(const FloatArray& image, const FloatArray& kernel,
                                const std::string& method, double noise, bool srgb,
                                const std::string& forward_model) {
  const cv::Mat view = ImageView(image), k = Kernel(kernel);
  const DeconvOptions options = Deconv(method, noise, forward_model);
  cv::Mat latent;
  {
    py::gil_scoped_release release;
    latent = Deconvolve(LinearInput(view, srgb), k, options).latent;
  }
  return Output(std::move(latent), srgb, static_cast<int>(image.ndim()));
}

py::array_t<float> PyDeconvolveField(const FloatArray& image, const std::string& field_path,
                                     const std::string& method, double noise, bool srgb,
                                     const std::string& forward_model) {
  const cv::Mat view = ImageView(image);
  const DeconvOptions options = Deconv(method, noise, forward_model);
  cv::Mat latent;
  {
    py::gil_scoped_release release;
    const KernelField field = ReadKernelField(field_path);
    Require(field.width() == view.cols && field.height() == view.rows,
            "the kernel field is for another image size");
    latent = DeconvolveField(LinearInput(view, srgb), field, options).latent;
  }
  return Output(std::move(latent), srgb, static_cast<int>(image.ndim()));
}

PhotoOptions Options(const Camera& camera, double exposure_start_s, double exposure_s, int width,
                     int height) {
  Require(std::isfinite(exposure_start_s), "exposure_start must be finite (seconds, camera clock)");
  Require(std::isfinite(exposure_s) && exposure_s > 0 && exposure_s <= 60,
          "exposure must be in (0, 60] s");
  PhotoOptions o;
  o.camera = width > 0 ? CameraForImage(camera, width, height) : camera;
  o.exposure.start_ns = SecondsToNs(exposure_start_s);
  o.exposure.duration_ns = SecondsToNs(exposure_s);
  o.exposure.readout_ns = o.camera.readout_ns;
  return o;
}

// The field as numpy: the kernels [tiles_y, tiles_x, kh, kw] and the header of a field file.
py::dict FieldToPython(const KernelField& field) {
  py::dict out = ToPython(KernelFieldHeader(field));
  const int kh = 2 * field.MaxRadiusY() + 1, kw = 2 * field.MaxRadiusX() + 1;
  py::array_t<float> kernels({field.tiles_y(), field.tiles_x(), kh, kw});
  float* data = kernels.mutable_data();
  std::fill(data, data + kernels.size(), 0.0f);
  for (int i = 0; i < field.size(); ++i) {
    const cv::Mat& k = field.kernels()[i];
    cv::Mat slot(kh, kw, CV_32F, data + static_cast<std::size_t>(i) * kh * kw);
    k.copyTo(slot(cv::Rect((kw - k.cols) / 2, (kh - k.rows) / 2, k.cols, k.rows)));
  }
  out["kernels"] = kernels;
  return out;
}

py::dict PyKernelField(const ImuLog& log, const Camera& camera, double exposure_start_s,
                       double exposure_s, int width, int height, const std::string& grid) {
  Require(grid == "restore" || grid == "kernels", "grid must be \"restore\" or \"kernels\"");
  Require((width > 0) == (height > 0), "give width and height together");
  const PhotoOptions options = Options(camera, exposure_start_s, exposure_s, width, height);
  KernelField field;
  {
    py::gil_scoped_release release;
    const CameraMotion motion = PhotoMotion(log, options);
    field = BuildKernelField(motion, options.camera, options.exposure, options.kernels);
    if (grid == "restore") field = PhotoRestorationField(motion, field, options);
  }
  return FieldToPython(field);
}

py::tuple PyDeblurPhoto(const FloatArray& image, const ImuLog& log, const Camera& camera,
                        double exposure_start_s, double exposure_s, const std::string& method,
                        double noise, bool srgb, const std::string& forward_model, bool guard) {
  const cv::Mat view = ImageView(image);
  PhotoOptions options = Options(camera, exposure_start_s, exposure_s, view.cols, view.rows);
  options.deconv = Deconv(method, noise, forward_model);
  options.guard.enabled = guard;
  PhotoResult result;
  {
    py::gil_scoped_release release;
    result = DeblurPhoto(LinearInput(view, srgb), log, options);
  }
  return py::make_tuple(Output(std::move(result.latent), srgb, static_cast<int>(image.ndim())),
                        ToPython(result.report));
}

void RegisterErrors(py::module_& m) {
  static py::exception<IoError> io(m, "IoError", PyExc_OSError);
  static py::exception<ParseError> parse(m, "ParseError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const IoError& e) {
      PyErr_SetString(io.ptr(), e.what());
    } catch (const ParseError& e) {
      PyErr_SetString(parse.ptr(), e.what());
    }
  });
}

void RegisterTypes(py::module_& m) {
  py::class_<ImuLog>(m, "ImuLog", "A gyro (and optional accelerometer) log: read_imu(path)")
      .def_property_readonly("begin_s", [](const ImuLog& l) { return l.begin_ns() * 1e-9; })
      .def_property_readonly("end_s", [](const ImuLog& l) { return l.end_ns() * 1e-9; })
      .def_property_readonly("source", &ImuLog::source)
      .def(
          "gyro",
          [](const ImuLog& l) {
            const SensorSeries& g = l.gyro_rad_s();
            py::array_t<double> t(static_cast<py::ssize_t>(g.t_ns.size()));
            py::array_t<double> w({static_cast<py::ssize_t>(g.values.size()), py::ssize_t{3}});
            for (std::size_t i = 0; i < g.t_ns.size(); ++i) {
              t.mutable_at(i) = g.t_ns[i] * 1e-9;
              for (int a = 0; a < 3; ++a) w.mutable_at(i, a) = g.values[i][a];
            }
            return py::make_tuple(t, w);
          },
          "(times in s on the IMU clock, N×3 rad/s in IMU axes)");
  py::class_<Camera>(m, "Camera", "Intrinsics and timing: read_camera(path)")
      .def_readonly("width", &Camera::width)
      .def_readonly("height", &Camera::height)
      .def_readonly("fx", &Camera::fx)
      .def_readonly("fy", &Camera::fy)
      .def_readonly("cx", &Camera::cx)
      .def_readonly("cy", &Camera::cy)
      .def_property_readonly("readout_s", [](const Camera& c) { return c.readout_ns * 1e-9; })
      .def_property_readonly("time_offset_s",
                             [](const Camera& c) { return c.time_offset_ns * 1e-9; });
}

}  // namespace
}  // namespace unshake::python

// The module's init function has C linkage: defined outside the namespaces.
PYBIND11_MODULE(unshake, m) {
  using namespace unshake;
  using namespace unshake::python;
  m.doc() = "unshake: remove motion blur using gyro logs (docs/python.md)";
  RegisterErrors(m);
  RegisterTypes(m);
  m.def(
      "read_imu",
      [](const std::string& path, const std::string& format) {
        py::gil_scoped_release release;
        return ReadImuLog(path, ParseImuFormat(format));
      },
      py::arg("path"), py::arg("format") = "auto");
  m.def(
      "read_camera", [](const std::string& path) { return ReadCameraJson(path); }, py::arg("path"));
  m.def(
      "read_image",
      [](const std::string& path, bool srgb) {
        cv::Mat image;
        {
          py::gil_scoped_release release;
          image = ReadImage(path, srgb);  // srgb: the stored values, not decoded
        }
        return ToNumpy(image, image.channels() == 1 ? 2 : 3);
      },
      py::arg("path"), py::arg("srgb") = false,
      "An image file as float32 H×W or H×W×3 (BGR, as OpenCV), linear unless srgb=True");
  m.def(
      "write_image",
      [](const std::string& path, const FloatArray& image, bool srgb) {
        const cv::Mat view = ImageView(image);
        py::gil_scoped_release release;
        WriteImage(path, view, {.bit_depth = 8, .linear = srgb});
      },
      py::arg("path"), py::arg("image"), py::arg("srgb") = false,
      "Writes a linear image as 8-bit sRGB (srgb=True: the values as they are), atomically");
  m.def("deconvolve", &PyDeconvolve, py::arg("image"), py::arg("kernel"),
        py::arg("method") = "auto", py::arg("noise") = -1.0, py::arg("srgb") = false,
        py::arg("forward_model") = "auto",
        "Restores an image blurred by one kernel (as `unshake deconvolve`)");
  m.def("deconvolve_field", &PyDeconvolveField, py::arg("image"), py::arg("field_path"),
        py::arg("method") = "auto", py::arg("noise") = -1.0, py::arg("srgb") = false,
        py::arg("forward_model") = "auto",
        "Restores with a kernel-field file (as `unshake deconvolve --kernel-field`)");
  m.def("kernel_field", &PyKernelField, py::arg("log"), py::arg("camera"),
        py::arg("exposure_start"), py::arg("exposure"), py::arg("width") = 0, py::arg("height") = 0,
        py::arg("grid") = "restore",
        "The kernel field of an exposure: a dict of the field-file header and 'kernels'");
  m.def("deblur_photo", &PyDeblurPhoto, py::arg("image"), py::arg("log"), py::arg("camera"),
        py::arg("exposure_start"), py::arg("exposure"), py::arg("method") = "auto",
        py::arg("noise") = -1.0, py::arg("srgb") = false, py::arg("forward_model") = "auto",
        py::arg("guard") = true,
        "Deblurs a photo from its gyro log (as `unshake photo`): (image, report dict)");
}
