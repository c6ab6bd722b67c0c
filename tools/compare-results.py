import json, sys, os, math
a, b = sys.argv[1], sys.argv[2]
bad = 0; nfiles = 0
def cmp(x, y, path, scale):
    global bad
    if isinstance(x, dict) and isinstance(y, dict):
        if set(x) != set(y):
            print("keys differ", path, set(x) ^ set(y)); bad += 1; return
        for k in x: cmp(x[k], y[k], path + "." + k, scale)
    elif isinstance(x, list) and isinstance(y, list):
        if len(x) != len(y): print("len differ", path); bad += 1; return
        sc = max([abs(v) for v in x if isinstance(v, (int, float)) and not isinstance(v, bool)] + [scale])
        for i, (u, v) in enumerate(zip(x, y)): cmp(u, v, f"{path}[{i}]", sc)
    elif isinstance(x, (int, float)) and isinstance(y, (int, float)) and not isinstance(x, bool):
        if x == y: return
        if abs(x - y) <= 1e-12 * max(abs(x), abs(y)) or abs(x - y) <= 1e-14 * scale: return
        print("num differ", path, x, y); bad += 1
    elif x != y:
        print("differ", path, repr(x)[:80], repr(y)[:80]); bad += 1
for root, _, files in os.walk(a):
    for f in files:
        pa = os.path.join(root, f); pb = os.path.join(b, os.path.relpath(pa, a))
        nfiles += 1
        if not os.path.exists(pb): print("missing", pb); bad += 1; continue
        ta, tb = open(pa, 'rb').read(), open(pb, 'rb').read()
        ta = ta.replace(a.encode(), b.encode())
        if ta == tb: continue
        try:
            ja, jb = json.loads(ta), json.loads(tb)
        except Exception:
            print("text differs", pa); bad += 1; continue
        cmp(ja, jb, f, 0.0)
print(f"{nfiles} files, {bad} differences"); sys.exit(1 if bad else 0)
