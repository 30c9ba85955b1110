# Installation and packaging (docs/install.md), included at the end of the root CMakeLists.txt,
# once every module exists.
#
#   cmake --install build --prefix P    P/include/synmov/...       the public headers, the paths
#                                                                  of the tree (synmov/lib.h, ...)
#                                       P/lib/libsynmov_<m>.a      the modules (static, PIC)
#                                       P/lib/cmake/synmov/        find_package(synmov CONFIG)
#                                       P/lib/pkgconfig/synmov.pc  pkg-config synmov
#                                       P/bin/synmov               the program (apps/)
#   cpack -G DEB (in the build folder)  synmov_<version>_<arch>.deb of the same files under /usr
#
# Every module installs itself (synmov_module, cmake/SynmovCompileOptions.cmake); here: the
# umbrella target synmov::synmov, the export set, the package and pkg-config files, CPack.
include(CMakePackageConfigHelpers)

get_property(_synmov_modules GLOBAL PROPERTY SYNMOV_MODULES)
set(_synmov_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/synmov)

# synmov::synmov: every module this build made, for users who do not want to choose.
add_library(synmov_all INTERFACE)
add_library(synmov::synmov ALIAS synmov_all)
target_link_libraries(synmov_all INTERFACE synmov::lib)
foreach(_m IN LISTS _synmov_modules)
  target_link_libraries(synmov_all INTERFACE synmov::${_m})
endforeach()
set_target_properties(synmov_all PROPERTIES EXPORT_NAME synmov)
install(TARGETS synmov_all EXPORT synmovTargets COMPONENT dev)

install(EXPORT synmovTargets NAMESPACE synmov:: DESTINATION ${_synmov_cmake_dir} COMPONENT dev)

# The list the config file checks components against and finds dependencies for.
set(SYNMOV_EXPORTED_MODULES lib ${_synmov_modules})
list(JOIN SYNMOV_EXPORTED_MODULES ", " SYNMOV_EXPORTED_MODULES_TEXT)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/synmovConfig.cmake.in
  ${PROJECT_BINARY_DIR}/package/synmovConfig.cmake INSTALL_DESTINATION ${_synmov_cmake_dir})
# Before 1.0 a minor release may change the API (semantic versioning's 0.y rule), so a
# consumer asking for 0.1 accepts 0.1.z only; from 1.0 on, the same major version.
if(PROJECT_VERSION_MAJOR EQUAL 0)
  set(_synmov_compat SameMinorVersion)
else()
  set(_synmov_compat SameMajorVersion)
endif()
write_basic_package_version_file(${PROJECT_BINARY_DIR}/package/synmovConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY ${_synmov_compat})
install(FILES ${PROJECT_BINARY_DIR}/package/synmovConfig.cmake
              ${PROJECT_BINARY_DIR}/package/synmovConfigVersion.cmake
  DESTINATION ${_synmov_cmake_dir} COMPONENT dev)

# pkg-config: the archives in link order (a module before the modules it uses: the reverse of
# the order they were made in), then what they use. The archives are static, so their
# dependencies are needed by every link, not only by --static ones: they are in Requires and
# Libs, not in the .private fields. Embree 3 has no .pc file; its library is named directly.
set(_synmov_pc_libs "")
set(_synmov_reversed ${_synmov_modules})
list(REVERSE _synmov_reversed)
foreach(_m IN LISTS _synmov_reversed)
  string(APPEND _synmov_pc_libs " -lsynmov_${_m}")
endforeach()
set(_synmov_pc_requires "glm nlohmann_json >= 3.10 OpenImageIO libcrypto")
set(_synmov_pc_extra_libs "")
if("gl_backend" IN_LIST _synmov_modules)
  string(APPEND _synmov_pc_requires " osmesa")
endif()
if("serve" IN_LIST _synmov_modules)
  string(APPEND _synmov_pc_requires " grpc++ protobuf")
endif()
if("rays" IN_LIST _synmov_modules)
  # rays/ found it in its own folder; the imported target is local to it.
  find_package(embree 3 REQUIRED)
  get_target_property(_synmov_embree_configs embree IMPORTED_CONFIGURATIONS)
  list(GET _synmov_embree_configs 0 _synmov_embree_config)
  get_target_property(_synmov_embree embree IMPORTED_LOCATION_${_synmov_embree_config})
  get_filename_component(_synmov_embree_dir ${_synmov_embree} DIRECTORY)
  get_filename_component(_synmov_embree_name ${_synmov_embree} NAME)
  string(REGEX REPLACE "^lib([^.]+)\\..*$" "\\1" _synmov_embree_name ${_synmov_embree_name})
  string(APPEND _synmov_pc_extra_libs " -L${_synmov_embree_dir} -l${_synmov_embree_name}")
endif()
string(APPEND _synmov_pc_extra_libs " -pthread")
if(NOT SYNMOV_SANITIZE STREQUAL "")
  # A sanitized build's archives call the sanitizers' runtimes (synmov_export_sanitizer_link).
  string(APPEND _synmov_pc_extra_libs " -fsanitize=${SYNMOV_SANITIZE}")
endif()
# prefix relative to the .pc file's folder, so that the file is right under any --prefix and
# inside the .deb (CPack's staging folder never appears in it).
file(RELATIVE_PATH _synmov_pc_up /p/${CMAKE_INSTALL_LIBDIR}/pkgconfig /p)
string(REGEX REPLACE "/$" "" _synmov_pc_up ${_synmov_pc_up})
set(SYNMOV_PC_PREFIX "\${pcfiledir}/${_synmov_pc_up}")
set(SYNMOV_PC_REQUIRES ${_synmov_pc_requires})
set(SYNMOV_PC_LIBS "-L\${libdir}${_synmov_pc_libs}${_synmov_pc_extra_libs}")
set(SYNMOV_SUMMARY "synthetic surveillance movies of a museum with exact ground truth")
configure_file(${PROJECT_SOURCE_DIR}/cmake/synmov.pc.in ${PROJECT_BINARY_DIR}/package/synmov.pc
  @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/package/synmov.pc
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT dev)

install(FILES ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/docs/install.md
  DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT dev)

# CPack: one Debian package with everything installed above, and whatever else installs into the
# same tree (the Python module, python/). Why one package, and why its Depends name -dev
# packages: docs/install.md.
set(SYNMOV_DEB_MAINTAINER "synmov maintainers <maintainers@users.noreply.project.example>"
  CACHE STRING "Maintainer field of the Debian package (cpack -G DEB)")
set(CPACK_PACKAGE_NAME synmov)
set(CPACK_PACKAGE_VENDOR "synmov")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${SYNMOV_SUMMARY}")
# Lines of at most 80 columns, as Debian's control files want them (CPack indents each).
string(JOIN "\n" CPACK_PACKAGE_DESCRIPTION
  "synmov renders a multi-room museum in which groups of visitors walk, watched"
  "by virtual surveillance cameras, and gives for every frame the exact ground"
  "truth a vision engineer needs to score a people tracker or a foreground and"
  "shadow segmenter: RGB, metric depth, instance ids, object ids, shadow labels"
  "and calibration. Deterministic and headless: a frame is reproduced bit for"
  "bit on any x86-64 machine."
  "This package has the synmov program, the C++ library (static archives,"
  "headers, the CMake package synmov::synmov, pkg-config synmov) and, where it"
  "was built, the Python module.")
set(CPACK_PACKAGE_CONTACT "${SYNMOV_DEB_MAINTAINER}")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_GENERATOR DEB)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${SYNMOV_DEB_MAINTAINER}")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
# The program's and the Python module's shared libraries become Depends by dpkg-shlibdeps.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# What a CMake or pkg-config consumer of the static archives needs besides: headers the public
# headers include (glm), the libraries the archives call with their link-time .so files and the
# files the package file finds them by, and pkg-config itself (synmovConfig.cmake uses it).
set(_synmov_deb_depends libglm-dev nlohmann-json3-dev libopenimageio-dev libssl-dev pkg-config)
if("rays" IN_LIST _synmov_modules)
  list(APPEND _synmov_deb_depends libembree-dev)
endif()
if("gl_backend" IN_LIST _synmov_modules)
  list(APPEND _synmov_deb_depends libosmesa6-dev)
endif()
if("serve" IN_LIST _synmov_modules)
  list(APPEND _synmov_deb_depends libgrpc++-dev libprotobuf-dev)
endif()
if(TARGET synmov_python)
  # The Python module (python/) hands out numpy arrays, and an extension module is built for
  # one minor version of CPython (its ABI tag): python3 (>= 3.X), python3 (<< 3.X+1).
  list(APPEND _synmov_deb_depends python3-numpy)
  get_property(_synmov_py GLOBAL PROPERTY SYNMOV_PYTHON_EXECUTABLE)
  if(_synmov_py)
    execute_process(COMMAND ${_synmov_py} -c
      "import sys; print(f'{sys.version_info[0]}.{sys.version_info[1]};{sys.version_info[0]}.{sys.version_info[1] + 1}')"
      OUTPUT_VARIABLE _synmov_py_range OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _synmov_py_rc)
    if(_synmov_py_rc EQUAL 0)
      list(GET _synmov_py_range 0 _synmov_py_lo)
      list(GET _synmov_py_range 1 _synmov_py_hi)
      list(APPEND _synmov_deb_depends "python3 (>= ${_synmov_py_lo})" "python3 (<< ${_synmov_py_hi})")
    endif()
  endif()
endif()
list(JOIN _synmov_deb_depends ", " CPACK_DEBIAN_PACKAGE_DEPENDS)
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "g++ | clang, cmake")
set(CPACK_STRIP_FILES OFF)
include(CPack)
