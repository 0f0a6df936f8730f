#!/usr/bin/env python3
"""A simulator as a softik rig: speaks the rig protocol (hw/PROTOCOL.md) on
stdin/stdout and answers with a constant-curvature actuator whose chambers
lengthen as l_i/l0 - (l0/l_i)^3 = k p_i (the paper's eqs. 19-22).

    softik collect grid --rig exec:"python3 hw/examples/rig_adapter.py" --out s.csv
Options: --noise-mm SD (Gaussian tip noise, default 0), --seed N (default:
$SOFTIK_SEED, which softik sets from its --seed), --max-kpa P. softik's
--rig-config FILE arrives as $SOFTIK_RIG_CONFIG: a JSON object whose keys
l0_mm, d_mm, k_per_mpa, noise_mm and max_kpa set those constants (others are
ignored); --ideal arrives as $SOFTIK_RIG_IDEAL=1 and turns the noise off.
Standard library only. Copy it and replace tip() with your simulator.
"""
import binascii, json, math, os, random, sys

L0, D, K = 210.0, 20.0, 2.128          # rest length mm, chamber offset mm, 1/MPa
ANGLES = [math.radians(a) for a in (90, 210, 330)]
args = dict(zip(sys.argv[1::2], sys.argv[2::2]))
NOISE, MAX_KPA = float(args.get("--noise-mm", 0)), float(args.get("--max-kpa", 200))
if os.environ.get("SOFTIK_RIG_CONFIG"):
    with open(os.environ["SOFTIK_RIG_CONFIG"], encoding="utf-8") as f:
        config = json.load(f)
    if isinstance(config, dict):
        L0, D, K = (float(config.get(k, v)) for k, v in (("l0_mm", L0), ("d_mm", D), ("k_per_mpa", K)))
        NOISE, MAX_KPA = float(config.get("noise_mm", NOISE)), float(config.get("max_kpa", MAX_KPA))
if os.environ.get("SOFTIK_RIG_IDEAL") == "1":
    NOISE = 0.0
rng = random.Random(int(args.get("--seed", os.environ.get("SOFTIK_SEED", 1))))
p = [0.0, 0.0, 0.0]

def stretch(kpa):                       # solve l/l0 - (l0/l)^3 = k P for l/l0 (Newton)
    lam = 1.0
    for _ in range(30):
        lam -= (lam - lam ** -3 - K * kpa / 1000) / (1 + 3 * lam ** -4)
    return lam

def tip():
    l = [L0 * stretch(x) for x in p]
    mean = sum(l) / 3
    cx = -2 * sum(li * math.cos(a) for li, a in zip(l, ANGLES)) / (3 * mean * D)
    cy = -2 * sum(li * math.sin(a) for li, a in zip(l, ANGLES)) / (3 * mean * D)
    kappa, phi = math.hypot(cx, cy), math.atan2(cy, cx)
    if kappa < 1e-12:
        x, y, z = 0.0, 0.0, mean
    else:
        theta = kappa * mean
        r = (1 - math.cos(theta)) / kappa
        x, y, z = r * math.cos(phi), r * math.sin(phi), math.sin(theta) / kappa
    return [v + rng.gauss(0, NOISE) if NOISE > 0 else v for v in (x, y, z)]

def send(seq, *words):
    body = " ".join([str(seq)] + [str(w) for w in words])
    sys.stdout.write("%s*%04X\n" % (body, binascii.crc_hqx(body.encode(), 0xFFFF)))
    sys.stdout.flush()

for line in sys.stdin:
    body, _, crc = line.strip().rpartition("*")
    if not body or crc.upper() != "%04X" % binascii.crc_hqx(body.encode(), 0xFFFF):
        send(0, "ERR", 1, "CRC"); continue
    seq, verb, *rest = body.split() + [""]
    rest = [w for w in rest if w]
    if verb == "HELLO":  send(seq, "OK", "HELLO", 1, "rig-adapter", "1.0", "set,read,vent,ping,limits,tip")
    elif verb == "LIMITS": send(seq, "OK", "LIMITS", "0.000", "%.3f" % MAX_KPA)
    elif verb == "SET":
        try: want = [float(w) for w in rest]
        except ValueError: want = []
        if len(want) != 3: send(seq, "ERR", 5, "ARGUMENT")
        elif any(not 0 <= w <= MAX_KPA for w in want): send(seq, "ERR", 4, "LIMIT")
        else: p = want; send(seq, "OK", "SET", *["%.3f" % w for w in p])
    elif verb == "READ": send(seq, "OK", "READ", *["%.3f" % w for w in p])
    elif verb == "VENT": p = [0.0, 0.0, 0.0]; send(seq, "OK", "VENT")
    elif verb == "PING": send(seq, "OK", "PING", "active" if any(p) else "vented")
    elif verb == "TIP":  send(seq, "OK", "TIP", *["%.4f" % v for v in tip()])
    else: send(seq, "ERR", 3, "UNKNOWN")
