# Finds CHOLMOD from Debian's libsuitesparse-dev (SuiteSparse 5.x ships no CMake package).
# Defines the imported target SuiteSparse::CHOLMOD.
#
# CHOLMOD's supernodal factorization spends its time in BLAS (dgemm, dsyrk, dtrsm). Debian's
# Ceres package links ATLAS's generic (untuned) libf77blas, and whichever BLAS comes first in
# the program's library list serves every caller; OpenBLAS (libopenblas-dev) is put first
# here: the 1M-face ABF++ benchmark took 19 s with it against 25.7 s with ATLAS first.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
find_library(CHOLMOD_LIBRARY cholmod)
find_library(SUITESPARSE_CONFIG_LIBRARY suitesparseconfig)
find_library(OPENBLAS_LIBRARY openblas)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(CHOLMOD REQUIRED_VARS CHOLMOD_LIBRARY CHOLMOD_INCLUDE_DIR SUITESPARSE_CONFIG_LIBRARY
                                  OPENBLAS_LIBRARY)
if(CHOLMOD_FOUND AND NOT TARGET SuiteSparse::CHOLMOD)
  add_library(SuiteSparse::CHOLMOD UNKNOWN IMPORTED)
  set_target_properties(SuiteSparse::CHOLMOD PROPERTIES
    IMPORTED_LOCATION "${CHOLMOD_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${CHOLMOD_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${OPENBLAS_LIBRARY};${SUITESPARSE_CONFIG_LIBRARY}")
endif()
