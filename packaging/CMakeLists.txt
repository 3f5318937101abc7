# Installation of the desktop entry and icon, and a Debian package of the applications via CPack
# (`cpack -G DEB` in a release build folder).
if(SWAN_BUILD_GUI)
  install(FILES swan-studio.desktop DESTINATION share/applications)
  install(FILES swan-studio.svg DESTINATION share/icons/hicolor/scalable/apps)
endif()

# Data the applications load at run time (core/common/resources.h describes the lookup).
install(DIRECTORY ${PROJECT_SOURCE_DIR}/resources/ DESTINATION share/swan-studio/resources
        PATTERN "README.md" EXCLUDE)

set(CPACK_PACKAGE_NAME "swan-studio")
set(CPACK_PACKAGE_VENDOR "SWAN Studio")
set(CPACK_PACKAGE_CONTACT "SWAN Studio developers")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SECTION "graphics")
include(CPack)
