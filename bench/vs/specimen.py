"""The demlab bench --vs specimen file (bench/vs/specimen_file.cpp writes it), read by
run.py and, inside YADE's interpreter, by yade_bench.py: one reader for both.
`fail(message)` reports an error and does not return."""


def read_specimen(path, fail):
    try:
        with open(path) as f:
            text = f.read()
    except OSError as e:
        fail("cannot read the specimen file '%s': %s" % (path, e))
    spec = {"param": {}, "info": {}, "x": [], "r": [], "bonds": [], "path": path}
    it = (ln for ln in text.split("\n") if ln and not ln.startswith("#"))
    first = next(it, "")
    if first != "format demlab-vs-1":
        fail("%s: not a demlab bench --vs specimen file (expected 'format demlab-vs-1' first, got '%s')"
             % (path, first))
    for ln in it:
        f = ln.split()
        if f[0] == "problem":
            spec["problem"] = f[1]
        elif f[0] in ("param", "info"):
            spec[f[0]][f[1]] = float(f[2])
        elif f[0] == "particles":
            for _ in range(int(f[1])):
                x, y, z, r = map(float, next(it).split())
                spec["x"].append((x, y, z))
                spec["r"].append(r)
        elif f[0] == "bonds":
            for _ in range(int(f[1])):
                i, j = map(int, next(it).split())
                spec["bonds"].append((i, j))
        else:
            fail("%s: unknown line '%s'" % (path, ln))
    return spec
