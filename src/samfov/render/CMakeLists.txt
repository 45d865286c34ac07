find_package(PkgConfig REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
pkg_check_modules(SAMFOV_EGL REQUIRED IMPORTED_TARGET egl glesv2)
if(NOT TARGET apriltag::apriltag)
  find_package(apriltag REQUIRED)
  set_target_properties(apriltag::apriltag PROPERTIES IMPORTED_GLOBAL TRUE)
endif()
# Offscreen renderer (EGL surfaceless + GLES 3). EGL, GLES, apriltag and OpenCV stay private: the public
# header scene_renderer.hpp includes only Eigen and samfov headers.
samfov_add_module(render
  SOURCES scene_renderer.cpp planar_target.cpp raster_pipeline.cpp gl_context.cpp lens_map.cpp
          image_effects.cpp mesh_builder.cpp tag_image.cpp image_files.cpp
  DEPS samfov::model samfov::perception
  PRIVATE_DEPS PkgConfig::SAMFOV_EGL apriltag::apriltag ${OpenCV_LIBS})
