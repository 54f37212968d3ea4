# What the operator console shows of the cameras (docs/server.md "Camera
# images and candidates"): downscaled JPEG images, throttled, and each
# camera's candidates with the 3D point / track association made of them.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs)

skywatch_library(display
  SOURCES camera_images.cc candidate_views.cc simulated_images.cc
  DEPS skywatch::events skywatch::core skywatch::surveillance skywatch::sim opencv_core opencv_imgproc opencv_imgcodecs)

skywatch_test(display_test
  SOURCES display_test.cc
  DEPS skywatch::display)
