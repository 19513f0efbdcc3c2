#include "mavis/sim/internal/egl_context.h"

#include <mutex>

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <fmt/format.h>
#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>

#include "mavis/base/errors.h"

namespace mavis::sim::internal {
namespace {

// The surfaceless display is initialised once per process and never terminated:
// eglTerminate would invalidate it for every other renderer in the process.
struct Display {
  EGLDisplay display = EGL_NO_DISPLAY;
  std::string error;
};

const Display& SurfacelessDisplay() {
  static Display d;
  static std::once_flag once;
  std::call_once(once, [] {
    const char* client_extensions = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (client_extensions == nullptr ||
        std::string(client_extensions).find("EGL_MESA_platform_surfaceless") == std::string::npos) {
      d.error = "EGL has no EGL_MESA_platform_surfaceless (is Mesa's libegl-mesa0 installed?)";
      return;
    }
    d.display = eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (d.display == EGL_NO_DISPLAY) {
      d.error = fmt::format("eglGetPlatformDisplay(surfaceless) failed (EGL error 0x{:x})",
                            eglGetError());
      return;
    }
    EGLint major = 0;
    EGLint minor = 0;
    if (eglInitialize(d.display, &major, &minor) != EGL_TRUE) {
      d.error = fmt::format("eglInitialize failed (EGL error 0x{:x})", eglGetError());
      d.display = EGL_NO_DISPLAY;
    }
  });
  return d;
}

}  // namespace

std::unique_ptr<EglContext> EglContext::Create(std::string* error) {
  const auto fail = [error](const std::string& why) {
    if (error != nullptr) *error = "no OpenGL context: " + why;
    return nullptr;
  };
  const Display& d = SurfacelessDisplay();
  if (d.display == EGL_NO_DISPLAY) return fail(d.error);
  const std::string extensions = eglQueryString(d.display, EGL_EXTENSIONS);
  if (extensions.find("EGL_KHR_surfaceless_context") == std::string::npos ||
      extensions.find("EGL_KHR_no_config_context") == std::string::npos) {
    return fail("the EGL display lacks EGL_KHR_surfaceless_context or EGL_KHR_no_config_context");
  }
  if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) return fail("eglBindAPI(EGL_OPENGL_API) failed");
  std::unique_ptr<EglContext> ctx(new EglContext);
  for (const auto& [major, minor] : {std::pair{4, 5}, std::pair{3, 3}}) {
    const EGLint attributes[] = {EGL_CONTEXT_MAJOR_VERSION,
                                 major,
                                 EGL_CONTEXT_MINOR_VERSION,
                                 minor,
                                 EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                 EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                 EGL_NONE};
    EGLContext c = eglCreateContext(d.display, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attributes);
    if (c != EGL_NO_CONTEXT) {
      ctx->display_ = d.display;
      ctx->context_ = c;
      ctx->major_ = major;
      ctx->minor_ = minor;
      break;
    }
  }
  if (ctx->context_ == nullptr) {
    return fail(fmt::format(
        "eglCreateContext for OpenGL 4.5 and 3.3 core failed (EGL error 0x{:x})", eglGetError()));
  }
  if (eglMakeCurrent(d.display, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx->context_) != EGL_TRUE) {
    return fail("eglMakeCurrent without a surface failed");
  }
  const auto gl_string = [](GLenum name) {
    const GLubyte* s = glGetString(name);
    return s == nullptr ? std::string("?") : std::string(reinterpret_cast<const char*>(s));
  };
  ctx->renderer_ = gl_string(GL_RENDERER);
  ctx->version_ = gl_string(GL_VERSION);
  return ctx;
}

EglContext::~EglContext() {
  if (context_ == nullptr) return;
  if (eglGetCurrentContext() == context_) {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  }
  eglDestroyContext(display_, context_);
}

void EglContext::MakeCurrent() const {
  if (eglGetCurrentContext() == context_) return;
  MAVIS_CHECK(eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_) == EGL_TRUE,
              "eglMakeCurrent failed (EGL error 0x{:x})", eglGetError());
}

}  // namespace mavis::sim::internal
