# Faces through dlib's HOG detector (Debian libdlib-dev): it needs no model file.
find_package(dlib REQUIRED)
unshake_add_stage(faces DEPS unshake_util unshake_image opencv_imgproc dlib::dlib TEST_DEPS opencv_imgcodecs)
