#!/usr/bin/env bash
# Regenerates the README pictures in docs/images/ with the editor's own renderer, headless (EGL on
# Mesa's surfaceless platform: no display, no GPU). Builds nothing; give it the built editor:
#   scripts/make_images.sh build/apps/editor/semcage-editor
# The seed-hand pictures need ../shared/data/seed (renders only; the models are not copied).
set -euo pipefail
[ $# -eq 1 ] && [ -x "$1" ] || { echo "usage: $0 PATH/TO/semcage-editor" >&2; exit 2; }
editor="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
cd "$(dirname "$0")/.."
out=docs/images
mkdir -p "$out"
shot() { "$editor" "$@" --width 800 --height 480; }

sample=data/sample
shot $sample/critter.off $sample/critter_cage.off -a $sample/critter.triant --level 1 --yaw 20 --pitch 10 \
  --screenshot $out/critter_level1.png
shot $sample/critter.off $sample/critter_cage.off -a $sample/critter.triant --level 2 --yaw 20 --pitch 10 \
  -s $sample/demo.script --screenshot $out/critter_edited.png
# The textured twin (critter.glb) after the same edit, as its author made it and in part colours.
shot $sample/critter.glb $sample/critter_cage.off -a $sample/critter.triant --level 2 --yaw 20 --pitch 10 \
  -s $sample/demo.script --screenshot $out/critter_glb_textured.png
echo "hide texture" | cat $sample/demo.script - > "${TMPDIR:-/tmp}/semcage_parts.script"
shot $sample/critter.glb $sample/critter_cage.off -a $sample/critter.triant --level 2 --yaw 20 --pitch 10 \
  -s "${TMPDIR:-/tmp}/semcage_parts.script" --screenshot $out/critter_glb_parts.png

# The scripted hand session (semcage gestures demo): the drag, then the two-hand rotation.
cli="$(dirname "$editor")/../cli/semcage"
hands=$(mktemp --suffix=.hands)
"$cli" gestures demo -o "$hands"
shot $sample/critter.off $sample/critter_cage.off -a $sample/critter.triant --hands "$hands" --hands-time 3.6 \
  --yaw 25 --pitch 15 --screenshot $out/critter_hands_drag.png
shot $sample/critter.off $sample/critter_cage.off -a $sample/critter.triant --hands "$hands" --hands-time 7.4 \
  --yaw 0 --pitch 20 --screenshot $out/critter_hands_rotate.png
rm -f "$hands"

# The editor's window itself (panels included), under an Xvfb server of its own: the critter at
# level 2 after the demo edit, and the enrolment window a few sentences in (espeak-ng reads them).
if command -v Xvfb >/dev/null && command -v espeak-ng >/dev/null && command -v sox >/dev/null; then
  state=$(mktemp -d)
  window() { tests/with-xvfb 1280x720x24 "$editor" "$@" --autosave-dir "$state" --msaa 0; }
  window $sample/critter.off $sample/critter_cage.off -a $sample/critter.triant --level 2 -s $sample/demo.script \
    --capture $out/editor_window.png --capture-after 1
  voice="$(dirname "$editor")/../voice/semcage-voice"
  if [ -x "$voice" ]; then
    reading=$(mktemp -d)
    n=0
    "$voice" --print-prompts | while IFS= read -r line; do
      n=$((n + 1))
      espeak-ng -v en-us -s 160 -w "$reading/raw.wav" "$line"
      sox -R "$reading/raw.wav" -r 16000 -c 1 "$reading/$(printf %02d $n).wav" pad 0 1.2
    done
    sox -R "$reading"/[0-9]*.wav "$reading/reading.wav"
    window $sample/critter.off $sample/critter_cage.off -a $sample/critter.triant --level 2 \
      --voice-enrol --voice-enrol-wav "$reading/reading.wav" --capture $out/editor_enrolment.png --capture-after 1.5
    rm -rf "$reading"
  fi
  rm -rf "$state"
else
  echo "Xvfb, espeak-ng or sox missing: window pictures not regenerated" >&2
fi

# semcage-vr's left eye, through the project's scripted OpenXR runtime: a still head looking down
# at the critter, a recording says "level two" and "select part snout", and the panel over the
# model shows what was heard and what it did.
vr="$(dirname "$editor")/../vr/semcage-vr"
runtime="$(dirname "$editor")/../../tools/xr_test_runtime/semcage_xr_test_runtime.json"
if [ -x "$vr" ] && [ -f "$runtime" ] && command -v espeak-ng >/dev/null && command -v sox >/dev/null; then
  xr=$(mktemp -d)
  for phrase in "level two" "select part snout"; do
    espeak-ng -v en-us -s 150 -w "$xr/raw.wav" "$phrase"
    sox -R "$xr/raw.wav" -r 16000 -c 1 "$xr/${phrase// /_}.wav" pad 0.5 0.8
  done
  sox -R "$xr/level_two.wav" "$xr/select_part_snout.wav" "$xr/talk.wav"
  # 6 s at 90 Hz: the head 1.6 m up, 27 degrees down, a narrow field of view, no hands.
  awk 'BEGIN { print "semcage-hands 1"; for (k = 0; k < 540; k++)
    printf "t %.6f head 0 1.6 0 -0.233445 0 0 0.972370 fov -0.52 0.52 0.4 -0.4 left - right -\n", k / 90 }' > "$xr/head.hands"
  printf 'semcage-xr-script 1\nhands head.hands\nrealtime\neye-size 800 600\nsnapshot 530 %s\n' "$xr/eye" > "$xr/s.xrscript"
  XR_RUNTIME_JSON="$runtime" SEMCAGE_XR_SCRIPT="$xr/s.xrscript" SEMCAGE_XR_LOG="$xr/log" \
    "$vr" $sample/critter.off $sample/critter_cage.off -a $sample/critter.triant --voice-wav "$xr/talk.wav" --no-sound
  scripts/ppm_to_png.py "$xr/eye-0.ppm" $out/vr_voice_panel.png
  rm -rf "$xr"
else
  echo "semcage-vr, its test runtime, espeak-ng or sox missing: the VR picture not regenerated" >&2
fi

seed=../shared/data/seed
if [ -f $seed/hand.obj ]; then
  hand=($seed/hand.obj $seed/hand_cage.obj -a $seed/hand.triant)
  shot "${hand[@]}" --level 1 --zoom 1.25 --screenshot $out/hand_level1.png
  shot "${hand[@]}" --level 2 --zoom 1.25 --hover-part Thumb --screenshot $out/hand_level2.png
  script=$(mktemp)
  printf 'select part "Index finger"\nrotate 0 1 0  0.6 1 0\ntranslate 0.3 0.6 0\n' > "$script"
  shot "${hand[@]}" --level 1 --zoom 1.25 --yaw 10 -s "$script" --screenshot $out/hand_index_edited.png
  # The same edit with each coordinate type: the index finger stretched 1.7 times along itself.
  printf 'level 1\nselect part "Index finger"\nstretch 1.7 0.3 1 0 selection\n' > "$script"
  for c in mvc green harmonic; do
    "$editor" "${hand[@]}" --coordinates $c -s "$script" --zoom 1.1 --yaw 10 --hide-cage --width 400 --height 440 \
      --screenshot $out/hand_coords_$c.png
  done
  rm -f "$script"
  # Cage vertex 25 holds the hand's most negative weight (-0.076): where MVC goes negative.
  shot "${hand[@]}" --zoom 1.25 --heat-map 25 --hide-control-points --screenshot $out/hand_heat_map.png
else
  echo "seed data not found at $seed: hand pictures not regenerated" >&2
fi
ls -la $out
