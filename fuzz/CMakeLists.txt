# SPDX-License-Identifier: Apache-2.0
# libFuzzer targets for the sequence readers (IRNUC_FUZZ=ON, clang): fuzz_npy (and calibration
# files), fuzz_tiff, fuzz_png, fuzz_pgm and fuzz_raw (layout from the first 8 bytes; file and
# stream). Seed corpora are in fuzz/corpus/<name>; scripts/fuzz.sh builds and runs them.
function(irnuc_fuzzer name ext)
  add_executable(fuzz_${name} fuzz_read.cpp)
  target_link_libraries(fuzz_${name} PRIVATE irnuc::io irnuc::core)
  target_compile_definitions(fuzz_${name} PRIVATE IRNUC_FUZZ_EXT="${ext}" ${ARGN})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endfunction()

irnuc_fuzzer(npy ".npy" IRNUC_FUZZ_CALIBRATION=1)
irnuc_fuzzer(tiff ".tif")
irnuc_fuzzer(png ".png")
irnuc_fuzzer(pgm ".pgm")
irnuc_fuzzer(raw ".bin" IRNUC_FUZZ_RAW=1)
