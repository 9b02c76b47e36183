#!/usr/bin/env bash
# Runs the malformed-input cases of tests/test_malformed_inputs.cpp through a built rotowarp, each
# through the command (and option) that reads it, and prints a Markdown table of what a user
# sees: the exit status, the first line of stderr, and whether the run left anything in its
# folder (an output under any name, a temporary beside one).
#   tools/malformed_table.sh [path/to/rotowarp]      (default: build/rotowarp)
# Needs python3 to write the inputs; warp and animate need a Vulkan device (lavapipe will do).
set -uo pipefail

bin=$(realpath "${1:-build/rotowarp}")
if [ ! -x "$bin" ]; then
  echo "malformed_table: $bin is not an executable (give the rotowarp binary as the argument)" >&2
  exit 1
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1

# The inputs, as the test makes them: the disc (96x64) and its rough drawing (closed outline of 12
# points, open seam of 3, a point feature), a 3-frame motion of it, and each malformed class.
python3 - <<'EOF' || exit 1
import json, math, os, struct, zlib

def png(w, h, rows):
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    raw = b"".join(b"\0" + bytes(r) for r in rows)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))

def disc(w, h):
    rows = []
    for y in range(h):
        row = []
        for x in range(w):
            v = 60 if math.hypot(x - 48, y - 32) < 20 else 190
            row += [v, (v + 7 * x) % 256, (v + 5 * y) % 256]
        rows.append(row)
    return png(w, h, rows)

def declaring(w, h):  # a whole 1x1 PNG whose IHDR (CRC included) declares w x h
    b = bytearray(png(1, 1, [[0, 0, 0]]))
    b[16:24] = struct.pack(">II", w, h)
    b[29:33] = struct.pack(">I", zlib.crc32(bytes(b[12:29])))
    return bytes(b)

def write(name, data):
    with open(name, "wb" if isinstance(data, bytes) else "w") as f:
        f.write(data)

good = disc(96, 64)
write("disc.png", good)
outline = [[48 + 24 * math.cos(k * math.pi / 6), 32 + 24 * math.sin(k * math.pi / 6)] for k in range(12)]
curves = [{"name": "outline", "closed": True, "points": outline},
          {"name": "seam", "closed": False, "tear": True, "points": [[30.5, 28.25], [36, 34], [31, 40.75]]},
          {"name": "dot", "closed": False, "points": [[80, 10]]}]
rough = {"format": "rotowarp.drawing/1", "width": 96, "height": 64, "curves": curves}
write("rough.drawing.json", json.dumps(rough))
frames = [{"index": k, "curves": [{"name": c["name"], "points": [[p[0] + 0.5 * k, p[1]] for p in c["points"]]}
                                  for c in curves]} for k in range(3)]
write("m.motion.json", json.dumps({"format": "rotowarp.motion/1", "width": 96, "height": 64, "fps": 25,
                                   "frames": frames}))
dot3 = json.loads(json.dumps(rough)); dot3["curves"][2]["points"] = [[78, 10], [80, 12], [82, 10]]
write("dot3.drawing.json", json.dumps(dot3))
seam2 = json.loads(json.dumps(rough)); seam2["curves"][1]["points"].pop(); seam2["curves"][2]["points"] = [[82, 10]]
write("seam2.drawing.json", json.dumps(seam2))

write("half.png", good[:len(good) // 2])
write("huge.png", declaring(100000, 100000))
write("many.png", declaring(30000, 30000))
write("zero.png", declaring(0, 64))
write("empty.png", b"")
write("text.png", "these bytes are not an image, whatever the name says\n")

def drawing_text(c):
    return '{"format": "rotowarp.drawing/1", "width": 96, "height": 64, "curves": [' + c + ']}'
def motion_text(f):
    return '{"format": "rotowarp.motion/1", "width": 96, "height": 64, "fps": 25, "frames": [' + f + ']}'
def curves_with(x):
    return ('{"name": "seam", "points": [[30.5, 28.25], [' + x + ', 34], [31, 40.75]]}, '
            '{"name": "dot", "points": [[80, 10]]}')
def frame(i, c):
    return '{"index": ' + str(i) + ', "curves": [' + c + ']}'

write("broken.drawing.json", drawing_text('{"name": "seam", "points": [[30.5, 28.25], '))
write("deep.drawing.json", "[" * 100000 + "]" * 100000)
text = drawing_text(curves_with("36"))
write("big.drawing.json", text + " " * ((64 << 20) + 1 - len(text)))  # valid JSON, 1 byte over the limit
for name, x in [("inf", "1e999"), ("low", "-1e308"), ("high", "1e308"), ("nan", "NaN")]:
    write(name + ".drawing.json", drawing_text(curves_with(x)))
write("twice.drawing.json", drawing_text(curves_with("36") + ', {"name": "seam", "points": [[1, 2]]}'))

ok = frame(0, curves_with("36"))
write("broken.motion.json", motion_text(ok + ', {"index": 1, "curves": ['))
write("deep.motion.json", "[" * 100000 + "]" * 100000)
write("big.motion.json", motion_text(ok))
with open("big.motion.json", "r+b") as f:
    f.truncate((2 << 30) + 1)  # sparse: too big to write, refused by its size alone
for name, x in [("inf", "1e999"), ("low", "-1e308"), ("high", "1e308"), ("nan", "NaN")]:
    write(name + ".motion.json", motion_text(ok + ", " + frame(1, curves_with(x))))
write("twice.motion.json", motion_text(frame(0, curves_with("36") + ', {"name": "dot", "points": [[1, 2]]}')))
short_seam = '{"name": "seam", "points": [[30.5, 28.25], [31, 40.75]]}, {"name": "dot", "points": [[80, 10]]}'
write("counts.motion.json", motion_text(ok + ", " + frame(1, short_seam)))
write("still.motion.json", motion_text(""))

os.makedirs("no_frames")
write("empty.mp4", b"")
os.makedirs("sizes")
for n in ("0000.png", "0001.png"):
    write("sizes/" + n, good)
write("sizes/0002.png", png(50, 40, [[0] * 150] * 40))
EOF

# A 16x16 JPEG (stb_image_write, quality 75), cut in half: the truncated JPEG.
base64 -d > small.jpg <<'EOF'
/9j/4AAQSkZJRgABAQAAAQABAAD/2wCEAAgGBgcGBQgHBwcJCQgKDBQNDAsLDBkSEw8UHRofHh0aHBwgJC4nICIsIxwcKDcpLDAx
NDQ0Hyc5PTgyPC4zNDIBCQkJDAsMGA0NGDIhHCEyMjIyMjIyMjIyMjIyMjIyMjIyMjIyMjIyMjIyMjIyMjIyMjIyMjIyMjIyMjIy
MjIyMv/AABEIABAAEAMBIgACEQEDEQH/xAGiAAABBQEBAQEBAQAAAAAAAAAAAQIDBAUGBwgJCgsQAAIBAwMCBAMFBQQEAAABfQEC
AwAEEQUSITFBBhNRYQcicRQygZGhCCNCscEVUtHwJDNicoIJChYXGBkaJSYnKCkqNDU2Nzg5OkNERUZHSElKU1RVVldYWVpjZGVm
Z2hpanN0dXZ3eHl6g4SFhoeIiYqSk5SVlpeYmZqio6Slpqeoqaqys7S1tre4ubrCw8TFxsfIycrS09TV1tfY2drh4uPk5ebn6Onq
8fLz9PX29/j5+gEAAwEBAQEBAQEBAQAAAAAAAAECAwQFBgcICQoLEQACAQIEBAMEBwUEBAABAncAAQIDEQQFITEGEkFRB2FxEyIy
gQgUQpGhscEJIzNS8BVictEKFiQ04SXxFxgZGiYnKCkqNTY3ODk6Q0RFRkdISUpTVFVWV1hZWmNkZWZnaGlqc3R1dnd4eXqCg4SF
hoeIiYqSk5SVlpeYmZqio6Slpqeoqaqys7S1tre4ubrCw8TFxsfIycrS09TV1tfY2dri4+Tl5ufo6ery8/T19vf4+fr/2gAMAwEA
AhEDEQA/APP7DQunyV01hoXT5K6Ww0Lp8ldPYaF0+StMXmvmLh/O9tT/2Q==
EOF
head -c $(($(stat -c %s small.jpg) / 2)) small.jpg > half.jpg

images=(half.png half.jpg huge.png many.png zero.png empty.png text.png)
declare -A image_class=(
  [half.png]="truncated PNG" [half.jpg]="truncated JPEG" [huge.png]="PNG declaring 100000x100000"
  [many.png]="PNG declaring 30000x30000" [zero.png]="PNG declaring 0x64" [empty.png]="0-byte .png"
  [text.png]="text named .png")
drawings=(broken deep big inf low high nan twice)
declare -A drawing_class=(
  [broken]="malformed JSON" [deep]="100000 nested arrays" [big]="64 MiB + 1 of JSON" [inf]="coordinate 1e999"
  [low]="coordinate -1e308" [high]="coordinate 1e308" [nan]="coordinate NaN" [twice]="duplicate curve name")
motions=(broken deep big inf low high nan twice counts still)
declare -A motion_class=(
  [broken]="malformed JSON" [deep]="100000 nested arrays" [big]="2 GiB + 1 (sparse)" [inf]="coordinate 1e999"
  [low]="coordinate -1e308" [high]="coordinate 1e308" [nan]="coordinate NaN" [twice]="duplicate curve name in a frame"
  [counts]="point counts differ between frames" [still]="no frames")

names() { find . -mindepth 1 -maxdepth 1 ! -name stderr.txt -printf '%f\n' | sort; }

# case_row CLASS LABEL ARGS...: one row; whatever the run left in the folder is reported and removed.
case_row() {
  local class=$1 label=$2
  shift 2
  local before after left rc msg lines
  before=$(names)
  "$bin" "$@" 2> stderr.txt > /dev/null
  rc=$?
  after=$(names)
  left=$(comm -13 <(echo "$before") <(echo "$after") | tr '\n' ' ' | sed 's/ $//')
  if [ -n "$left" ]; then
    # shellcheck disable=SC2086  # the names are ours, without spaces
    rm -rf $left
  fi
  msg=$(head -n 1 stderr.txt)
  lines=$(wc -l < stderr.txt)
  [ "$lines" -gt 1 ] && msg="$msg (+$((lines - 1)) more lines)"
  msg=${msg//|/\\|}
  # shellcheck disable=SC2016  # the backquotes are Markdown
  printf '| %s | `%s` | %s | %s | %s |\n' "$class" "$label" "$rc" "$msg" "${left:-no}"
}

echo "| input class | command | exit code | message (first line of stderr) | output left? |"
echo "|---|---|---|---|---|"
draw=rough.drawing.json
for i in "${images[@]}"; do
  c=${image_class[$i]}
  case_row "$c" "snap --image $i" snap --image "$i" --drawing $draw -o out.drawing.json --overlay overlay.png
  case_row "$c" "warp --image $i" warp --image "$i" --from $draw --to $draw -o out.png --flow-out field.flo
  folder="with_${i//./_}"
  mkdir "$folder" && cp disc.png "$folder/0000.png" && cp "$i" "$folder/0001.${i##*.}"
  case_row "$c" "track --video $folder/ (as frame 1)" track --cpu --video "$folder" --drawing $draw -o out.motion.json
  case_row "$c" "animate --target $i" animate --motion m.motion.json --target "$i" --target-drawing $draw -o out.mp4
done
for d in "${drawings[@]}"; do
  c=${drawing_class[$d]} f=$d.drawing.json
  case_row "$c" "snap --drawing $f" snap --image disc.png --drawing "$f" -o out.drawing.json --overlay overlay.png
  case_row "$c" "warp --from $f" warp --image disc.png --from "$f" --to $draw -o out.png --flow-out field.flo
  case_row "$c" "warp --to $f" warp --image disc.png --from $draw --to "$f" -o out.png --flow-out field.flo
  case_row "$c" "track --drawing $f" track --cpu --video sizes --drawing "$f" -o out.motion.json
  case_row "$c" "retarget --source $f" retarget --motion m.motion.json --source "$f" --target $draw -o out.motion.json
  case_row "$c" "retarget --target $f" retarget --motion m.motion.json --source $draw --target "$f" -o out.motion.json
  case_row "$c" "animate --target-drawing $f" \
    animate --motion m.motion.json --target disc.png --target-drawing "$f" -o out.mp4
done
for m in "${motions[@]}"; do
  c=${motion_class[$m]} f=$m.motion.json
  case_row "$c" "retarget --motion $f" retarget --motion "$f" --source $draw --target $draw -o out.motion.json
  case_row "$c" "animate --motion $f" animate --motion "$f" --target disc.png --target-drawing $draw -o out.mp4
done
c="point feature (1 point) paired with a 3-point curve"
case_row "$c" "warp --to dot3.drawing.json" warp --image disc.png --from $draw --to dot3.drawing.json -o out.png
case_row "$c" "retarget --target dot3.drawing.json" \
  retarget --motion m.motion.json --source $draw --target dot3.drawing.json -o out.motion.json
case_row "$c" "animate --target-drawing dot3.drawing.json" \
  animate --motion m.motion.json --target disc.png --target-drawing dot3.drawing.json -o out.mp4
case_row "curves of 3 and 2 points paired (resampled by design, accepted)" "warp --to seam2.drawing.json" \
  warp --image disc.png --from $draw --to seam2.drawing.json -o out.png
for v in no_frames empty.mp4 sizes; do
  case $v in
    no_frames) c="video: empty folder of frames" ;;
    empty.mp4) c="video: 0-byte .mp4" ;;
    sizes) c="video: frame 2 of another size (50x40)" ;;
  esac
  case_row "$c" "track --video $v" track --cpu --video "$v" --drawing $draw -o out.motion.json
  case_row "$c" "animate --video $v" \
    animate --video "$v" --source-drawing $draw --target disc.png --target-drawing $draw -o out.mp4
done
