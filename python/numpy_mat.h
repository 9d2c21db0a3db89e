// numpy float32 arrays <-> cv::Mat without copies where the memory allows: an H×W or H×W×3
// C-contiguous float32 array is viewed in place; results are handed to numpy with the Mat's
// buffer (a capsule keeps it alive).
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <opencv2/core.hpp>
#include <string>

namespace unshake::python {

namespace py = pybind11;
using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

// A view of `array` (H×W or H×W×C, C = 1 or 3) as CV_32FC1/CV_32FC3; `array` must outlive it.
// Throws ValueError for other shapes.
inline cv::Mat ImageView(const FloatArray& array, const char* what = "image") {
  if (array.ndim() == 2 || (array.ndim() == 3 && (array.shape(2) == 1 || array.shape(2) == 3))) {
    const int channels = array.ndim() == 3 ? static_cast<int>(array.shape(2)) : 1;
    if (array.shape(0) < 1 || array.shape(1) < 1)
      throw py::value_error(std::string(what) + " is empty");
    return cv::Mat(static_cast<int>(array.shape(0)), static_cast<int>(array.shape(1)),
                   CV_32FC(channels), const_cast<float*>(array.data()));
  }
  throw py::value_error(std::string(what) + " must be float32 H×W or H×W×3 (got " +
                        std::to_string(array.ndim()) + " dimensions)");
}

// `mat` (CV_32FC1/3, continuous) as a numpy array of `ndim` 2 or 3 that owns its buffer.
inline py::array_t<float> ToNumpy(cv::Mat mat, int ndim) {
  if (!mat.isContinuous()) mat = mat.clone();
  auto* owner = new cv::Mat(std::move(mat));
  py::capsule keep(owner, [](void* p) { delete static_cast<cv::Mat*>(p); });
  std::vector<py::ssize_t> shape{owner->rows, owner->cols};
  if (ndim == 3) shape.push_back(owner->channels());
  return py::array_t<float>(shape, owner->ptr<float>(), keep);
}

}  // namespace unshake::python
