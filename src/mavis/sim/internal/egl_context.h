#pragma once

// EglContext: a headless OpenGL core-profile context on the EGL surfaceless platform
// (EGL_PLATFORM_SURFACELESS_MESA): Mesa's llvmpipe on a machine without a GPU, the GPU driver
// where there is one. Rendering goes to framebuffer objects; there is no window or pbuffer.

#include <memory>
#include <string>

namespace mavis::sim::internal {

class EglContext {
 public:
  // Tries OpenGL 4.5 core, then 3.3 core. Returns null and sets *error (when not null) to a
  // sentence saying what failed when no context can be made (no EGL, no Mesa, no driver).
  static std::unique_ptr<EglContext> Create(std::string* error);
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  // Makes this context current on the calling thread (cheap when it already is).
  void MakeCurrent() const;

  int major_version() const { return major_; }
  int minor_version() const { return minor_; }
  // GL_RENDERER and GL_VERSION, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)", "4.5 (Core Profile)".
  const std::string& renderer() const { return renderer_; }
  const std::string& version() const { return version_; }

 private:
  EglContext() = default;
  void* display_ = nullptr;
  void* context_ = nullptr;
  int major_ = 0;
  int minor_ = 0;
  std::string renderer_;
  std::string version_;
};

}  // namespace mavis::sim::internal
