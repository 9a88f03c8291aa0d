# The oracle backends (Bonmin, CBC) are linked privately; their headers stay in
# bonmin_backend.cpp and cbc_backend.cpp.
find_package(PkgConfig REQUIRED)
pkg_check_modules(FOOTFALL_COIN REQUIRED IMPORTED_TARGET bonmin cbc)
footfall_add_module(planning DEPENDS core PRIVATE_LIBS PkgConfig::FOOTFALL_COIN)
