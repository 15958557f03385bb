#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The GStreamer element against the CLI: gst-inspect lists it; a pipeline over a raw file equals
# `irnuc correct --out-dtype u16` bit for bit (kalman and the default); a state-location run in
# two halves equals one run; a size change warns and restarts; bad properties and states fail.
# Usage: gst_test.sh IRNUC_CLI PLUGIN_DIR WORK_DIR
set -euo pipefail
cli=$1
export GST_PLUGIN_PATH=$2
work=$3
rm -rf "$work" && mkdir -p "$work" && cd "$work"
# A private registry: the test neither reads nor writes the user's plugin cache.
export GST_REGISTRY=$work/registry.bin
if ! command -v gst-launch-1.0 >/dev/null || ! command -v gst-inspect-1.0 >/dev/null; then
  echo "skipped: gst-launch-1.0/gst-inspect-1.0 not installed (Debian: gstreamer1.0-tools)"
  exit 77
fi
fail() { echo "FAIL: $*" >&2; exit 1; }
# No pipeline may hang the test.
gst_launch=$(command -v gst-launch-1.0)
gst-launch-1.0() { timeout 120 "$gst_launch" "$@"; }

gst-inspect-1.0 irnuc >inspect.txt || fail "gst-inspect-1.0 irnuc"
for p in method state-location stats-interval threads gain-sigma mask gate window save-state; do
  grep -q "$p" inspect.txt || fail "gst-inspect lacks $p"
done
# Same defaults and ranges as the tables: a property's range is the union of the ranges of the
# methods that have it (mask 1..127; -1 added where one derives it from the data, gain-sigma),
# its default the first method's (mask: 17, the default method's), and its help gives each
# method's help, range and default: where methods mean different things by one name (beta of
# the Kalman filters and of kalman-mr), each method's own.
prop() { awk -v p="  $1 " 'index($0, p) == 1 {on = 1; print; next} on && /^  [a-z]/ {exit} on' inspect.txt; }
prop mask | grep -q 'Integer. Range: 1 - 127 Default: 17' || fail "mask range/default: $(prop mask)"
prop mask | grep -q 'kalman 21' || fail "mask per-method defaults"
prop mask | grep -q 'gated-lms: support side in pixels of the Gaussian filter' || fail "mask per-method help"
prop gain-sigma | grep -Eq 'Double. Range: +-1 - +10 Default: +-1' || fail "gain-sigma range: $(prop gain-sigma)"
prop edge-weight | grep -Eq 'Double. Range: +0 - +10000 ' || fail "edge-weight range: $(prop edge-weight)"
prop edge-weight | grep -q 'kalman-dg: .*valid 0 \.\. 1000;' || fail "edge-weight: kalman-dg's range"
prop beta | grep -q 'kalman-robust, kalman, kalman-dg: bias drift parameter' || fail "beta: kalman's help"
prop beta | grep -q 'kalman-mr: Gauss-Markov memory' || fail "beta: kalman-mr's help"
prop window | grep -Eq 'Double. Range: +1 - +1e\+09 ' || fail "window range: $(prop window)"
# Controllable exactly where the element applies a change mid-stream: threads (from the next
# frame) and stats-interval (read on every frame); the other parameters are read at start.
for p in threads stats-interval; do
  prop $p | grep -q 'controllable, changeable in NULL, READY, PAUSED or PLAYING state' ||
    fail "$p is not controllable: $(prop $p)"
done
for p in mask beta gain-sigma window adaptive; do
  prop $p | grep -q 'changeable only in NULL or READY state' || fail "$p flags: $(prop $p)"
  prop $p | grep -q controllable && fail "$p is marked controllable"
done
n_controllable=$(grep -c 'flags: .*controllable' inspect.txt)
[ "$n_controllable" -eq 2 ] || fail "$n_controllable controllable properties, not 2"
# `method` is an enum of the registered methods, default kalman-robust.
grep -A2 '^  method ' inspect.txt | grep -q 'Enum "GstIrnucMethod" Default: [0-9]*, "kalman-robust"' ||
  fail "method is not an enum defaulting to kalman-robust: $(grep -A3 '^  method ' inspect.txt)"
n=0
for m in $("$cli" methods | awk -F: '/^[a-z][a-z0-9-]*:/ {print $1}'); do
  grep -Eq "\([0-9]+\): $m +- " inspect.txt || fail "the method enum lacks $m"
  n=$((n + 1))
done
[ "$n" -ge 8 ] || fail "irnuc methods listed $n methods"

W=64 H=48 N=60
"$cli" simulate --size ${W}x${H} --frames $N -o in.u16 --truth t.npy 2>/dev/null
raw="--width $W --height $H --dtype u16"
src="filesrc location=in.u16 ! rawvideoparse width=$W height=$H format=gray16-le framerate=30/1"

for m in kalman kalman-robust; do
  gst-launch-1.0 -q $src ! irnuc method=$m threads=1 ! filesink location=gst-$m.u16 \
    || fail "pipeline $m"
  "$cli" correct in.u16 $raw --method $m --out-dtype u16 -o cli-$m.u16 2>/dev/null
  cmp gst-$m.u16 cli-$m.u16 || fail "$m: element and CLI differ"
done

# display: the CLI's --display, same names; unset, GRAY8 is stretched (auto, as the CLI's 8-bit
# video) and GRAY16_LE keeps the numbers (the bit-for-bit runs above). Each equals the CLI's
# output of the same stretch (written as TIFF, the raw formats take no stretch, then read back).
"$cli" convert in.u16 $raw --out-dtype u8 --display auto -o in8.tif 2>/dev/null
"$cli" convert in8.tif -o in.u8 2>/dev/null
src8="filesrc location=in.u8 ! rawvideoparse width=$W height=$H format=gray8 framerate=30/1"
raw8="--width $W --height $H --dtype u8 --method kalman --out-dtype u8"
gst-launch-1.0 -q $src8 ! irnuc method=kalman threads=1 ! filesink location=gst8-unset.u8 || fail "gray8"
gst-launch-1.0 -q $src8 ! irnuc method=kalman threads=1 display=none ! filesink location=gst8-none.u8 ||
  fail "gray8 display=none"
"$cli" correct in.u8 $raw8 --display auto -o cli8-auto.tif 2>/dev/null
"$cli" convert cli8-auto.tif -o cli8-auto.u8 2>/dev/null
"$cli" correct in.u8 $raw8 -o cli8-none.u8 2>/dev/null
cmp gst8-unset.u8 cli8-auto.u8 || fail "GRAY8 with display unset is not the CLI's --display auto"
cmp gst8-none.u8 cli8-none.u8 || fail "GRAY8 display=none is not the CLI's unstretched u8"
cmp -s gst8-unset.u8 gst8-none.u8 && fail "GRAY8: the auto stretch changed nothing"
gst-launch-1.0 -q $src ! irnuc method=kalman threads=1 display=fixed:2000:9000 ! \
  filesink location=gst-fixed.u16 || fail "display=fixed"
"$cli" correct in.u16 $raw --method kalman --out-dtype u16 --display fixed:2000:9000 \
  -o cli-fixed.tif 2>/dev/null
"$cli" convert cli-fixed.tif -o cli-fixed.u16 2>/dev/null
cmp gst-fixed.u16 cli-fixed.u16 || fail "display=fixed:2000:9000 differs from the CLI's"
if gst-launch-1.0 $src ! irnuc display=bright ! fakesink >bad7.txt 2>&1; then
  fail "display=bright ran"
fi
grep -q "display 'bright' is not auto, none or fixed" bad7.txt || fail "display: $(cat bad7.txt)"

# Resume: frames 0-29 save the state at EOS, frames 30-59 load it; equal to the one run.
fb=$((W * H * 2))
head -c $((30 * fb)) in.u16 >a.u16
tail -c $(((N - 30) * fb)) in.u16 >b.u16
for half in a b; do
  gst-launch-1.0 -q filesrc location=$half.u16 ! rawvideoparse width=$W height=$H \
    format=gray16-le framerate=30/1 ! irnuc method=kalman state-location=s.irnuc ! \
    filesink location=gst-$half.u16 || fail "state-location half $half"
  [ -f s.irnuc ] || fail "no state saved at EOS"
done
tail -c $(((N - 30) * fb)) cli-kalman.u16 >cli-b.u16
cmp gst-b.u16 cli-b.u16 || fail "state-location resume differs from one run"
"$cli" info s.irnuc | grep -q "frames:  $N seen" || fail "the saved state has not seen $N frames"

# A resolution change mid-stream: warning, restart, the stream goes on.
"$cli" simulate --size 32x24 --frames 5 -o small.u16 --truth t2.npy 2>/dev/null
gst-launch-1.0 concat name=c ! irnuc method=kalman ! fakesink \
  $src ! c. filesrc location=small.u16 ! rawvideoparse width=32 height=24 format=gray16-le \
  framerate=30/1 ! c. >size.txt 2>&1 || fail "size change stopped the pipeline: $(cat size.txt)"
grep -q "resolution changed from 64x48 to 32x24" size.txt || fail "no size-change warning"

# Bad properties fail at negotiation, naming what is wrong.
if gst-launch-1.0 $src ! irnuc method=nope ! fakesink >bad.txt 2>&1; then fail "method=nope ran"; fi
grep -q 'could not set property "method"' bad.txt || fail "bad method message: $(cat bad.txt)"
if gst-launch-1.0 $src ! irnuc method=kalman window=5 ! fakesink >bad2.txt 2>&1; then
  fail "kalman window=5 ran"
fi
grep -q "property 'window' does not apply to method kalman (it is a cs parameter)" bad2.txt \
  || fail "bad parameter: $(cat bad2.txt)"
# A value outside the property's range reaches the element (GLib alone would warn and keep the
# old value) and fails the pipeline, naming the method's range; so does one inside the
# property's range (the union over the methods) but outside the method's own.
if gst-launch-1.0 $src ! irnuc method=kalman mask=500 ! fakesink >bad5.txt 2>&1; then
  fail "mask=500 ran"
fi
grep -q "kalman: mask = 500 is outside \[1, 127\]" bad5.txt || fail "mask=500: $(cat bad5.txt)"
grep -q "out of range for property" bad5.txt && fail "mask=500: GLib refused it: $(cat bad5.txt)"
if gst-launch-1.0 $src ! irnuc method=kalman-dg edge-weight=5000 ! fakesink >bad5.txt 2>&1; then
  fail "kalman-dg edge-weight=5000 ran"
fi
grep -q "kalman-dg: edge-weight = 5000 is outside \[0, 1000\]" bad5.txt ||
  fail "edge-weight=5000: $(cat bad5.txt)"
# A double GLib calls invalid (NaN: its validation reports NaN as changed) would be dropped with
# a g_warning and the run would go on with the default: the element takes it (lax validation)
# and refuses it by name, as it does an infinite one and one outside the table's range.
for v in nan inf -inf 5; do
  if gst-launch-1.0 $src ! irnuc method=kalman alpha=$v ! fakesink >bad9.txt 2>&1; then
    fail "alpha=$v ran"
  fi
  grep -q "kalman: alpha = .* is outside \[0.9, 1\]" bad9.txt || fail "alpha=$v: $(cat bad9.txt)"
done
# The memory budget: caps whose frames would need more than max-memory fail negotiation saying
# what they need; a budget that holds them runs.
if gst-launch-1.0 $src ! irnuc max-memory=100k ! fakesink >bad10.txt 2>&1; then
  fail "max-memory=100k ran"
fi
grep -q "64x48 frames need .* above the memory budget of 102 kB" bad10.txt ||
  fail "max-memory: $(cat bad10.txt)"
gst-launch-1.0 -q $src ! irnuc max-memory=64M ! fakesink || fail "max-memory=64M"
if gst-launch-1.0 $src ! irnuc max-memory=lots ! fakesink >bad11.txt 2>&1; then
  fail "max-memory=lots ran"
fi
grep -q "memory size 'lots' is not a byte count" bad11.txt || fail "max-memory=lots: $(cat bad11.txt)"
# A state-location in a folder that does not exist fails when the element starts, before any
# frame (the save at end of stream would lose what the whole stream taught the filter).
if gst-launch-1.0 $src ! irnuc method=kalman state-location=no-such-dir/s.irnuc ! fakesink \
  >bad6.txt 2>&1; then
  fail "a state-location in a missing folder ran"
fi
grep -q "no-such-dir/s.irnuc: cannot save the state there: the folder 'no-such-dir' does not exist" \
  bad6.txt || fail "missing state folder: $(cat bad6.txt)"
grep -q "PLAYING" bad6.txt && fail "the pipeline reached PLAYING with a missing state folder"
# A state that cannot be saved at end of stream still fails the pipeline: /proc passes the
# check at start (a folder, writable for root) but takes no new file.
# (as root only: for anyone else /proc is not writable and the check at start refuses it).
if [ "$(id -u)" = 0 ]; then
  if gst-launch-1.0 $src ! irnuc method=kalman state-location=/proc/irnuc-test.irnuc ! fakesink \
    >bad8.txt 2>&1; then
    fail "a failed state save at EOS exited 0"
  fi
  grep -q "cannot save the state at end of stream" bad8.txt || fail "EOS save: $(cat bad8.txt)"
fi
# A state of another method or a damaged one is refused.
if gst-launch-1.0 $src ! irnuc method=kalman-dg state-location=s.irnuc ! fakesink >bad3.txt 2>&1
then fail "a kalman state loaded into kalman-dg"; fi
grep -q "s.irnuc: the state is of method kalman" bad3.txt || fail "other method: $(cat bad3.txt)"
# A FIFO nobody writes to is refused at once (opening it would wait for a writer forever).
mkfifo pipe.irnuc
t0=$(date +%s)
if timeout 30 "$gst_launch" $src ! irnuc method=kalman state-location=pipe.irnuc ! fakesink \
  >bad7.txt 2>&1; then
  fail "a FIFO state-location ran"
fi
[ $(($(date +%s) - t0)) -lt 20 ] || fail "a FIFO state-location hung: $(cat bad7.txt)"
grep -q "pipe.irnuc: not a regular file" bad7.txt || fail "FIFO state: $(cat bad7.txt)"
cp s.irnuc cut.irnuc && truncate -s -40 cut.irnuc
if gst-launch-1.0 $src ! irnuc method=kalman state-location=cut.irnuc ! fakesink >bad4.txt 2>&1
then fail "a truncated state loaded"; fi
grep -q "cut.irnuc: truncated" bad4.txt || fail "truncated state: $(cat bad4.txt)"

# stats-interval posts irnuc-stats element messages.
gst-launch-1.0 -m $src ! irnuc method=kalman-robust stats-interval=10 ! fakesink >stats.txt 2>&1
[ "$(grep -c 'irnuc-stats' stats.txt)" -eq $((N / 10)) ] || fail "stats messages: $(grep -c irnuc-stats stats.txt)"
grep -q 'updated-fraction' stats.txt || fail "no updated-fraction in the stats"
# A video file through decodebin, as the README shows (gstreamer1.0-plugins-good demuxes,
# gstreamer1.0-libav decodes and encodes; scripts/install-deps.sh installs both). The written
# file must keep every frame and its time: avenc_mpeg4 into matroskamux (GStreamer 1.22) gives
# frames without timestamps, a 0.017 s file; avimux and FFV1 in Matroska keep them.
if command -v ffmpeg >/dev/null && command -v ffprobe >/dev/null &&
   gst-inspect-1.0 avidemux >/dev/null 2>&1 && gst-inspect-1.0 avdec_mpeg4 >/dev/null 2>&1; then
  ffmpeg -v error -f lavfi -i testsrc=size=64x48:rate=60 -frames:v 30 -c:v mpeg4 -q:v 2 clip.avi
  for out in "avenc_mpeg4 pass=quant quantizer=2 ! avimux:clip-nuc.avi" \
             "avenc_ffv1 ! matroskamux:clip-nuc.mkv"; do
    file=${out##*:}
    gst-launch-1.0 -q filesrc location=clip.avi ! decodebin ! videoconvert ! \
      video/x-raw,format=GRAY8 ! irnuc method=kalman mask=3 ! videoconvert ! \
      ${out%:*} ! filesink location=$file >decode.txt 2>&1 ||
      fail "decodebin pipeline: $(cat decode.txt)"
    got=$(ffprobe -v error -count_frames -show_entries stream=avg_frame_rate,nb_read_frames \
          -of csv=p=0 $file)
    [ "$got" = "60/1,30" ] || fail "$file: wrote '$got', not 30 frames at 60/1"
    dur=$(ffprobe -v error -show_entries format=duration -of csv=p=0 $file)
    awk -v d="$dur" 'BEGIN { exit !(d > 0.49 && d < 0.51) }' ||
      fail "$file lasts '$dur' s, not the clip's 0.5 s"
  done
else
  echo "decodebin part skipped: needs ffmpeg, gstreamer1.0-plugins-good, gstreamer1.0-libav"
fi
echo "gst tests passed"
