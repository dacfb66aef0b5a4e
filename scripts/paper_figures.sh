#!/usr/bin/env bash
# Draws the reproduction figures of docs/reproduction.md from a database holding the campaigns of
# campaigns/paper/ (run them first: see docs/reproduction.md), and prints the numbers the report
# quotes (scripts/paper_numbers.py).
#
# Usage: scripts/paper_figures.sh DB [OUTDIR]      (OUTDIR default: docs/figures)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
PF="${PIPEFLOW:-$ROOT/build/pipeflow}"
[[ "${1:-}" == "-h" || "${1:-}" == "--help" || $# -lt 1 ]] && { sed -n '2,6p' "$0"; exit $(( $# < 1 ? 2 : 0 )); }
DB="$1" OUT="${2:-$ROOT/docs/figures}"
mkdir -p "$OUT"
command -v sqlite3 >/dev/null || { echo "paper_figures.sh: needs the sqlite3 shell (Debian package sqlite3)" >&2; exit 2; }
have() { sqlite3 "file:$DB?mode=ro" "SELECT count(*) FROM campaigns WHERE name = '$1'" 2>/dev/null | grep -qv '^0$'; }
run_of() {  # run_of CAMPAIGN TEXTURE_JSON SEED: the run id of that grid point
  sqlite3 "file:$DB?mode=ro" "SELECT a.run_id FROM campaign_grid a JOIN campaign_grid b ON a.run_id = b.run_id
    WHERE a.campaign = '$1' AND a.path = 'pipe.texture' AND a.value = '$2'
      AND b.path = 'initial.seed' AND b.value = $3"
}
if have fig2-mono-plain; then
  "$PF" plot phase --db "$DB" --campaign fig2-mono-plain --x volume_fraction --y pipe.aspect_ratio \
    --metric mass_flux_mean --out "$OUT/fig2-flux.png"
  "$PF" plot phase --db "$DB" --campaign fig2-mono-plain --x volume_fraction --y pipe.aspect_ratio \
    --metric flux_trend_relative --out "$OUT/fig2-trend.png"
  "$PF" plot fundamental --db "$DB" --campaign fig2-mono-plain \
    --out "$OUT/fig2-fundamental.png" --csv "$OUT/fig2-fundamental.csv"
fi
if have fig3-mono-helix; then
  "$PF" plot phase --db "$DB" --campaign fig3-mono-helix --x volume_fraction --y pipe.aspect_ratio \
    --facet pipe.texture --metric mass_flux_mean --out "$OUT/fig3-flux.png"
  "$PF" plot fundamental --db "$DB" --campaign fig3-mono-helix --facet pipe.texture \
    --out "$OUT/fig3-fundamental.png" --csv "$OUT/fig3-fundamental.csv"
fi
if have fig4-binary-textures; then
  for tex in '{"kind":"none"}:none' '{"kind":"helix","pitch":0.05}:helix50' '{"kind":"helix","pitch":0.01}:helix10' \
             '{"kind":"rings","pitch":0.025}:rings' '{"count":522,"kind":"random"}:random'; do
    json="${tex%:*}" name="${tex##*:}" id=""
    for seed in 1 2; do  # the first seed whose run is done
      cand="$(run_of fig4-binary-textures "$json" "$seed")"
      [[ -n "$cand" && "$(sqlite3 "file:$DB?mode=ro" "SELECT state FROM runs WHERE run_id = '$cand'")" == done ]] \
        && { id="$cand"; break; }
      [[ -n "$cand" ]] && echo "fig4 $name: seed $seed run $cand is not done, trying the next seed" >&2
    done
    [[ -n "$id" ]] || { echo "fig4 $name: no done run, no figure" >&2; continue; }
    # Space-time maps are ~1 MB each: the report embeds the 50 mm helix one only.
    [[ "$name" == helix50 ]] && "$PF" plot spacetime --db "$DB" --run "$id" --out "$OUT/fig4-spacetime-$name.png"
    "$PF" plot vfd --db "$DB" --run "$id" --out "$OUT/fig4-vfd-$name.png"
  done
fi
if have fig4b-binary-ratio2; then
  id="$(sqlite3 "file:$DB?mode=ro" "SELECT g.run_id FROM campaign_grid g JOIN runs r ON r.run_id = g.run_id
    WHERE g.campaign = 'fig4b-binary-ratio2' AND g.path = 'pipe.texture' AND g.value = '{\"kind\":\"none\"}'
      AND r.state = 'done'")"
  if [[ -n "$id" ]]; then
    "$PF" plot spacetime --db "$DB" --run "$id" --out "$OUT/fig4b-spacetime-none.png"
    "$PF" plot vfd --db "$DB" --run "$id" --out "$OUT/fig4b-vfd-none.png"
  fi
fi
if have fig5-6-binary-grid; then
  "$PF" plot phase --db "$DB" --campaign fig5-6-binary-grid --x volume_fraction --y pipe.aspect_ratio \
    --facet pipe.texture --metric mass_flux_mean --out "$OUT/fig5-flux.png"
  "$PF" plot vfd --db "$DB" --campaign fig5-6-binary-grid --x volume_fraction --y pipe.aspect_ratio \
    --facet pipe.texture --out "$OUT/fig6-vfd.png"
fi
# The segregation search (docs/reproduction.md): one campaign per size ratio, drawn across them.
seg=() labels=()
for c in seg-ratio-1.33:4:3 seg-ratio-1.5:3:2 seg-ratio-2:2 seg-ratio-3:3; do
  name="${c%%:*}"
  have "$name" && { seg+=("$name"); labels+=("${c#*:}"); }
done
if ((${#seg[@]})); then
  camps="$(IFS=,; echo "${seg[*]}")" labs="$(IFS=,; echo "${labels[*]}")"
  "$PF" plot across --db "$DB" --campaigns "$camps" --labels "$labs" --x pipe.texture --growth \
    --title "Segregation search: each index over its random-mixture floor, by size ratio (rows) and texture" \
    --bar-label "index / floor (1 = mixed)" \
    --metric vfd_last_third_over_floor --metric lacey_last_third_over_floor --metric radial_last_third_over_floor \
    --out "$OUT/seg-map.png"
  "$PF" plot across --db "$DB" --campaigns "$camps" --labels "$labs" --x pipe.texture --growth \
    --title "Segregation search: radial index S_r (> 0: small grains nearer the wall), by size ratio and texture" \
    --metric radial_segregation --out "$OUT/seg-radial-index.png"
  "$PF" plot across --db "$DB" --campaigns "$camps" --labels "$labs" --x pipe.texture \
    --title "Segregation search: texture collisions per grain per second, large (s0) and small (s1) grains" \
    --bar-label "contact onsets with texture spheres per grain [1/s]" \
    --metric collision_rate_texture_s0 --metric collision_rate_texture_s1 --out "$OUT/seg-collisions.png"
  # Radial profiles of the middle ratio (2), seed 1: plain pipe and the three periodic textures.
  if have seg-ratio-2; then
    ids=() names=()
    for tex in '{"kind":"none"}:plain' '{"grain_diameter":0.0024,"kind":"helix","pitch":0.01}:helix 10 mm' \
               '{"grain_diameter":0.0024,"kind":"helix","pitch":0.05}:helix 50 mm' \
               '{"grain_diameter":0.0024,"kind":"rings","pitch":0.025}:rings 25 mm'; do
      id="$(run_of seg-ratio-2 "${tex%:*}" 1)"
      [[ -n "$id" && "$(sqlite3 "file:$DB?mode=ro" "SELECT state FROM runs WHERE run_id = '$id'")" == done ]] \
        && { ids+=(--run "$id"); names+=("${tex##*:}"); }
    done
    ((${#ids[@]})) && "$PF" plot radial --db "$DB" "${ids[@]}" --labels "$(IFS=,; echo "${names[*]}")" \
      --out "$OUT/seg-radial-profiles.png"
  fi
fi
# Segregation at the paper's scale (docs/reproduction.md): campaign (a), its layering controls and the Fig. 6 map.
grid_run() {  # grid_run CAMPAIGN TEXTURE_JSON PATH VALUE [PATH VALUE ...]: the done run of that texture with each PATH = VALUE
  local campaign="$1" texture="$2" joins="" k=0
  shift 2
  while (($#)); do
    joins+=" JOIN campaign_grid g$k ON g$k.run_id = t.run_id AND g$k.campaign = t.campaign AND g$k.path = '$1' AND g$k.value = $2"
    k=$((k + 1))
    shift 2
  done
  sqlite3 "file:$DB?mode=ro" "SELECT t.run_id FROM campaign_grid t$joins JOIN runs r ON r.run_id = t.run_id
    WHERE t.campaign = '$campaign' AND t.path = 'pipe.texture' AND t.value = '$texture' AND r.state = 'done'"
}
if have seg-paper-pipe; then
  for tex in '{"kind":"none"}:plain' '{"grain_diameter":0.0012,"kind":"helix","pitch":0.05}:helix50-small' \
             '{"grain_diameter":0.0024,"kind":"helix","pitch":0.05}:helix50-large'; do
    json="${tex%:*}" name="${tex##*:}"
    mix="$(grid_run seg-paper-pipe "$json" initial.seed 1)"
    [[ -n "$mix" ]] || { echo "seg-paper-pipe $name: seed 1 not done, no figure" >&2; continue; }
    "$PF" plot vfd --db "$DB" --run "$mix" --out "$OUT/seg-paper-vfd-$name.png"
    # The mixture beside each of its species alone in the same pipe (D/d 5 with 2.4 mm, 10 with 1.2 mm).
    large="$(grid_run seg-paper-pipe-layering "$json" pipe.aspect_ratio 5)"
    small="$(grid_run seg-paper-pipe-layering "$json" pipe.aspect_ratio 10)"
    if [[ -n "$large" && -n "$small" ]]; then
      "$PF" plot radial --db "$DB" --run "$mix" --run "$large" --run "$small" --overlay \
        --labels "mixture,2.4 mm grains alone,1.2 mm grains alone" --out "$OUT/seg-paper-radial-$name.png"
    fi
    [[ "$name" == helix50-small ]] && "$PF" plot spacetime --db "$DB" --run "$mix" --out "$OUT/seg-paper-spacetime-$name.png"
  done
fi
# The map's figures once some of its runs are done (it runs for hours, in pieces).
if [[ "$(sqlite3 "file:$DB?mode=ro" "SELECT count(*) FROM campaign_runs JOIN runs USING (run_id)
         WHERE campaign = 'seg-fig6-map' AND state = 'done'" 2>/dev/null)" -gt 0 ]]; then
  # VFD over its floor on one normalised scale for the three walls (1 = mixed), and the core share.
  "$PF" plot phase --db "$DB" --campaign seg-fig6-map --x volume_fraction --y pipe.aspect_ratio \
    --facet pipe.texture --metric vfd_over_floor --range 0.5:2 --out "$OUT/fig6-vfd-over-floor.png"
  "$PF" plot phase --db "$DB" --campaign seg-fig6-map --x volume_fraction --y pipe.aspect_ratio \
    --facet pipe.texture --metric core_share_over_random --range 0.5:1.5 --out "$OUT/fig6-core-share.png"
  # Where the map's VFD / floor is among its highest, at phi = 0.1 (seed 1): what the species do
  # along the pipe (docs/reproduction.md, "Verdicts at the paper's scale").
  for point in '{"kind":"none"}|0.1|6|plain' '{"grain_diameter":0.0024,"kind":"helix","pitch":0.01}|0.1|5|helix10'; do
    IFS='|' read -r json phi ar name <<<"$point"
    run="$(grid_run seg-fig6-map "$json" volume_fraction "$phi" pipe.aspect_ratio "$ar" initial.seed 1)"
    [[ -n "$run" ]] && "$PF" plot spacetime --db "$DB" --run "$run" --out "$OUT/fig6-spacetime-$name-phi$phi-D$ar.png"
  done
fi
/usr/bin/python3 "$ROOT/scripts/paper_numbers.py" "$DB" | tee "$OUT/numbers.md"
echo "figures in $OUT"
