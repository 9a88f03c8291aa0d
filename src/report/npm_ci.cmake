# Installs viewer/node_modules from the lock file, unless the installed tree is already newer
# than the lock (npm ci always deletes and reinstalls; several build folders share the tree).
set(installed "${VIEWER_DIR}/node_modules/.package-lock.json")
set(esbuild "${VIEWER_DIR}/node_modules/.bin/esbuild")
if(EXISTS "${installed}" AND EXISTS "${esbuild}" AND EXISTS "${VIEWER_DIR}/node_modules/three/package.json"
   AND NOT "${VIEWER_DIR}/package-lock.json" IS_NEWER_THAN "${installed}")
  message(STATUS "viewer: node_modules is up to date")
else()
  execute_process(COMMAND "${NPM}" ci --no-audit --no-fund --prefer-offline
                  WORKING_DIRECTORY "${VIEWER_DIR}" RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "viewer: 'npm ci' failed in ${VIEWER_DIR} (configure with -DFOOTFALL_BUILD_VIEWER=OFF to build without the 3D view)")
  endif()
endif()
get_filename_component(stamp_dir "${STAMP}" DIRECTORY)
file(MAKE_DIRECTORY "${stamp_dir}")
file(TOUCH "${STAMP}")
