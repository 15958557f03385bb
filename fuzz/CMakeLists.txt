# SPDX-License-Identifier: Apache-2.0
# libFuzzer targets (IRNUC_FUZZ=ON, clang; scripts/fuzz.sh builds and runs them, seed corpora in
# fuzz/corpus/<name>, named without data extensions: each target names its own scratch file):
# the sequence readers fuzz_npy (and calibration files), fuzz_tiff,
# fuzz_png, fuzz_pgm and fuzz_raw (layout from the first 8 bytes; file and stream); fuzz_folder
# (image folders), fuzz_badpixels (--bad-pixels maps, set on a corrector and run), fuzz_state
# (.irnuc state files, restored and run for one frame) and fuzz_video (libav through a memory
# AVIO, with IRNUC_WITH_VIDEO). They link the I/O library and a core whose SIMD kernels the
# sanitized build compiles for one target only (HWY_COMPILE_ONLY_STATIC, see scripts/fuzz.sh).
function(irnuc_fuzzer name src)
  add_executable(fuzz_${name} ${src})
  target_link_libraries(fuzz_${name} PRIVATE irnuc::io irnuc::core)
  target_compile_definitions(fuzz_${name} PRIVATE ${ARGN})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endfunction()

irnuc_fuzzer(npy fuzz_read.cpp IRNUC_FUZZ_EXT=".npy" IRNUC_FUZZ_CALIBRATION=1)
irnuc_fuzzer(tiff fuzz_read.cpp IRNUC_FUZZ_EXT=".tif")
irnuc_fuzzer(png fuzz_read.cpp IRNUC_FUZZ_EXT=".png")
irnuc_fuzzer(pgm fuzz_read.cpp IRNUC_FUZZ_EXT=".pgm")
irnuc_fuzzer(raw fuzz_read.cpp IRNUC_FUZZ_EXT=".bin" IRNUC_FUZZ_RAW=1)
irnuc_fuzzer(folder fuzz_folder.cpp)
irnuc_fuzzer(badpixels fuzz_folder.cpp IRNUC_FUZZ_BADPIXELS=1)
irnuc_fuzzer(state fuzz_state.cpp)
if(TARGET irnuc_video)
  irnuc_fuzzer(video fuzz_video.cpp)
  target_link_libraries(fuzz_video PRIVATE irnuc::video)
endif()
