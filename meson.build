project(
  'gearsun',
  'c',
  version: '0.1.0',
  license: 'MIT',
  meson_version: '>= 1.1.0',
  default_options: ['c_std=c11', 'warning_level=2', 'buildtype=release', 'b_ndebug=if-release'],
)

cc = meson.get_compiler('c')
py = import('python').find_installation(pure: false)
m_dep = cc.find_library('m', required: false)

# SUNDIALS: its CMake package first (7.x names the target SUNDIALS::cvode,
# 6.x SUNDIALS::cvode_shared), then the plain libraries.
sundials_missing = 'SUNDIALS (CVODE) was not found. Install it first: ' + \
  'Debian/Ubuntu: apt-get install libsundials-dev; Fedora: dnf install sundials-devel; ' + \
  'conda: conda install -c conda-forge sundials; Homebrew: brew install sundials.'
sundials_dep = dependency('SUNDIALS', method: 'cmake', modules: ['SUNDIALS::cvode', 'SUNDIALS::arkode', 'SUNDIALS::nvecserial'],
                          required: false)
if not sundials_dep.found()
  sundials_dep = dependency('SUNDIALS', method: 'cmake',
                            modules: ['SUNDIALS::cvode_shared', 'SUNDIALS::arkode_shared',
                                       'SUNDIALS::nvecserial_shared'],
                            required: false)
endif
if not sundials_dep.found()
  sun_libs = []
  foreach name : ['sundials_cvode', 'sundials_arkode', 'sundials_nvecserial']
    lib = cc.find_library(name, required: false)
    if not lib.found()
      error(sundials_missing)
    endif
    sun_libs += lib
  endforeach
  # SUNDIALS 7 moved the shared core into libsundials_core.
  core = cc.find_library('sundials_core', required: false)
  if core.found()
    sun_libs += core
  endif
  if not cc.has_header('cvode/cvode.h')
    error(sundials_missing)
  endif
  sundials_dep = declare_dependency(dependencies: sun_libs)
endif
if not cc.has_header('cvode/cvode.h', dependencies: sundials_dep)
  error(sundials_missing)
endif
sun_major = cc.get_define('SUNDIALS_VERSION_MAJOR', prefix: '#include <sundials/sundials_config.h>',
                          dependencies: sundials_dep)
message('SUNDIALS major version: ' + sun_major)
if sun_major.to_int() >= 7
  core = cc.find_library('sundials_core', required: false, dirs: [])
  if core.found()
    sundials_dep = declare_dependency(dependencies: [sundials_dep, core])
  endif
endif

add_project_arguments(cc.get_supported_arguments(['-Wshadow', '-Wstrict-prototypes']), language: 'c')

inc = include_directories('csrc')
libgearsun = shared_library(
  'gearsun',
  ['csrc/backlash.c', 'csrc/excitation.c', 'csrc/events.c', 'csrc/flight.c', 'csrc/contact.c', 'csrc/integrator.c', 'csrc/solver.c', 'csrc/lyapunov.c', 'csrc/batch.c', 'csrc/flow.c'],
  include_directories: inc,
  dependencies: [sundials_dep, m_dep, dependency('threads')],
  gnu_symbol_visibility: 'default',
  install: true,
  install_dir: py.get_install_dir() / 'gearsun',
)

cffi_src = custom_target(
  'gearsun_cffi_c',
  input: ['gearsun/_ffi_build.py', 'csrc/gearsun.h'],
  output: '_gearsun_cffi.c',
  command: [py, '@INPUT0@', '@INPUT1@', '@OUTPUT@'],
)

py.extension_module(
  '_gearsun_cffi',
  cffi_src,
  include_directories: inc,
  link_with: libgearsun,
  # cffi's generated code is not ours to warn about.
  c_args: cc.get_supported_arguments(['-Wno-unused-parameter', '-Wno-missing-field-initializers']),
  install: true,
  subdir: 'gearsun',
  install_rpath: '$ORIGIN',
)

# Every Python file of the package; the binding generator is build-only.
install_subdir(
  'gearsun',
  install_dir: py.get_install_dir(),
  exclude_files: ['_ffi_build.py'],
  exclude_directories: ['__pycache__'],
)
