#!/usr/bin/env bash
# The four learning curves of lesson 4's `curves` widget, recorded from real `reforco train` runs
# and written to static/data/curves.json:
#   rising   CartPole-v1, the module's values (preset course), 50,000 steps: still going up.
#   plateau  the same command for 200,000 steps: reaches 500, CartPole's maximum, and stays.
#   falling  CartPole-v1 with learning_rate 0.01, n_epochs 30, clip_range 0.5: learns, then one
#            update too large collapses the policy, and it never comes back.
#   noisy    ReachGoal-v0 (lesson 3) with 8 envs and n_steps 1024: each update brings ~40 new
#            episodes whose returns differ by thousands, so ep_rew_mean jumps around its trend.
# Each run writes one JSON object per rollout (--log-json, SB3's logger keys); python3 (stdlib
# only) keeps [time/total_timesteps, rollout/ep_rew_mean] and words each explanation from the data.
#
# Usage, from the repo root (one run at a time, on one thread; a few seconds each):
#   bench/lesson_curves.sh
#   REFORCO=path/to/reforco bench/lesson_curves.sh   # use that binary instead of building
#   LOGS=/tmp/elsewhere bench/lesson_curves.sh       # where the logs and models go
# Defaults: LOGS=/tmp/reforco-curves (the commands in the JSON name it, so they run as shown).
set -euo pipefail

cd "$(dirname "$0")/.."

case "${1:-}" in -h|--help) sed -n '2,19p' "$0"; exit 0 ;; esac

if [ -z "${REFORCO:-}" ]; then
    cargo build --release >&2
    REFORCO=./target/release/reforco
fi
LOGS=${LOGS:-/tmp/reforco-curves}
OUT=static/data/curves.json
mkdir -p "$LOGS" "$(dirname "$OUT")"
export RAYON_NUM_THREADS=1 OMP_NUM_THREADS=1

SPECS="$LOGS/specs.jsonl"
: >"$SPECS"

# run KIND ARGS…: trains with ARGS, logging to $LOGS/KIND.jsonl, and records the command as a
# student would type it (the reforco command line; the log and model files are this script's).
run() {
    local kind=$1
    shift
    local shown="reforco train $*"
    local args=("$@" --out "$LOGS/$kind.safetensors" --log-json "$LOGS/$kind.jsonl")
    echo "== $kind: $shown" >&2
    rm -f "$LOGS/$kind.jsonl"
    "$REFORCO" train "${args[@]}" >"$LOGS/$kind.out" 2>&1
    python3 -c 'import json, sys; print(json.dumps({"kind": sys.argv[1], "command": sys.argv[2], "log": sys.argv[3]}))' \
        "$kind" "$shown" "$LOGS/$kind.jsonl" >>"$SPECS"
}

run rising --env CartPole-v1 --preset course --timesteps 50000 --seed 0
run plateau --env CartPole-v1 --preset course --timesteps 200000 --seed 0
run falling --env CartPole-v1 --preset course --timesteps 150000 --seed 0 --learning_rate 0.01 --n_epochs 30 --clip_range 0.5
run noisy --env ReachGoal-v0 --preset course --timesteps 200000 --seed 0 --n_envs 8 --n_steps 1024

python3 - "$SPECS" "$OUT" <<'EOF'
import json
import statistics
import sys

specs_path, out_path = sys.argv[1], sys.argv[2]


def num(x, decimals=0):
    """A number as pt-BR writes it: 1.234,5."""
    s = f"{x:,.{decimals}f}"
    return s.replace(",", "\0").replace(".", ",").replace("\0", ".").replace("-", "−")


def steps(x):
    return num(round(x))


def env_of(command):
    words = command.split()
    return words[words.index("--env") + 1]


def load(path):
    rows = [json.loads(line) for line in open(path) if line.strip()]
    points = [
        [int(r["time/total_timesteps"]), round(r["rollout/ep_rew_mean"], 2)]
        for r in rows
        if r.get("rollout/ep_rew_mean") is not None
    ]
    if len(points) < 5:
        sys.exit(f"{path}: only {len(points)} rollouts with rollout/ep_rew_mean")
    return rows, points


def rising(rows, points):
    first, last = points[0][1], points[-1][1]
    tail = [p for p in points if p[0] >= points[-1][0] - 10000]
    gain = tail[-1][1] - tail[0][1]
    if not (last > first + 100 and gain > 0):
        sys.exit(f"rising: the curve does not rise ({first} -> {last}, last 10k: {gain:+.1f})")
    return (
        "Subindo: CartPole-v1 em 50 mil passos",
        f"Os valores do módulo (os padrões do SB3), pelos mesmos 50 mil passos do primeiro exemplo do curso. "
        f"A média sai de {num(first)} e chega a {num(last)}, e ainda subia no fim (+{num(gain)} "
        f"nos últimos 10 mil passos). O máximo do CartPole é 500: há espaço para melhorar, então vale treinar mais.",
    )


def plateau(rows, points):
    top = max(p[1] for p in points)
    reach = next(p[0] for p in points if p[1] >= 499.5)
    after = [p[1] for p in points if p[0] >= reach]
    if top < 499.5 or min(after) < 490:
        sys.exit(f"plateau: not a plateau at the maximum (top {top}, min after reaching it {min(after)})")
    return (
        "Platô: o mesmo treino por 200 mil passos",
        f"O mesmo comando do gráfico “subindo”, por 200 mil passos. A média chega a 500, o máximo do CartPole "
        f"(cada passo com a haste de pé vale 1, e o episódio acaba em 500 passos), em {steps(reach)} passos e fica lá "
        f"até o fim: nos {steps(points[-1][0] - reach)} passos seguintes ela não desce de {num(min(after))}. "
        f"Este platô está no topo da escala: aqui “convergiu” é verdade.",
    )


def falling(rows, points):
    peak_i = max(range(len(points)), key=lambda i: points[i][1])
    peak_step, peak = points[peak_i]
    after = points[peak_i + 1]
    last = points[-1][1]
    kl_row = max(rows, key=lambda r: r.get("train/approx_kl", 0))
    kl, kl_step = kl_row["train/approx_kl"], kl_row["time/total_timesteps"]
    if not (peak > 2 * last and peak_i < len(points) - 5 and max(p[1] for p in points[peak_i + 1 :]) < peak / 2):
        sys.exit(f"falling: no rise then fall (peak {peak} at {peak_step}, last {last})")
    return (
        "Descendo: learning_rate alto demais",
        f"learning_rate 0,01 (33 vezes o padrão), n_epochs 30 e clip_range 0,5: cada atualização mexe muito na política. "
        f"A média sobe até {num(peak)} em {steps(peak_step)} passos e, numa única atualização, despenca para "
        f"{num(after[1], 1)} ({steps(after[0])} passos). "
        + (f"A atualização feita no pico" if kl_step == peak_step else f"A atualização de {steps(kl_step)} passos")
        + f" teve train/approx_kl de {num(kl, 1)} (com os valores do módulo ela não passa de 0,02), e a entropia foi a zero: a política passou a "
        f"empurrar o carrinho sempre para o mesmo lado, pior que o acaso, e não voltou (termina em {num(last, 1)}).",
    )


def noisy(rows, points):
    ys = [p[1] for p in points]
    jumps = [abs(b - a) for a, b in zip(ys, ys[1:])]
    per_update = statistics.median(
        r["time/total_timesteps"] / r["time/iterations"] / r["rollout/ep_len_mean"]
        for r in rows
        if r.get("rollout/ep_len_mean")
    )
    downs = sum(1 for a, b in zip(ys, ys[1:]) if b < a)
    if downs < len(ys) // 4:
        sys.exit(f"noisy: the curve is smooth ({downs} falls in {len(ys)} points)")
    return (
        "Ruidoso: ReachGoal-v0 com 8 ambientes",
        f"O ReachGoal-v0 da lição 3, com 8 ambientes e n_steps 1024: cada atualização traz uns {num(per_update)} "
        f"episódios novos para a média dos últimos 100. A recompensa é menos a distância ao objetivo a cada passo, "
        f"então o retorno de um episódio depende de onde o robô começa e vai de centenas a milhares negativos. "
        f"Por isso a média pula, em mediana, {num(statistics.median(jumps))} de um ponto ao seguinte (e cai em "
        f"{downs} das {len(ys) - 1} atualizações) mesmo com a política mudando pouco. A tendência, de {num(ys[0])} "
        f"para {num(ys[-1])}, é o que importa.",
    )


WORDING = {"rising": rising, "plateau": plateau, "falling": falling, "noisy": noisy}

curves = []
for line in open(specs_path):
    spec = json.loads(line)
    rows, points = load(spec["log"])
    title, explanation = WORDING[spec["kind"]](rows, points)
    curves.append(
        {
            "kind": spec["kind"],
            "title_pt": title,
            "explanation_pt": explanation,
            "env": env_of(spec["command"]),
            "command": spec["command"],
            "points": points,
        }
    )
    print(f"{spec['kind']}: {len(points)} points, {points[0][1]} -> {points[-1][1]}", file=sys.stderr)

with open(out_path, "w") as f:
    json.dump(curves, f, ensure_ascii=False, separators=(",", ":"))
    f.write("\n")
print(f"wrote {out_path}", file=sys.stderr)
EOF
