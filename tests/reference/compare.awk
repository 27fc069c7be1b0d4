# compare.awk: one reference table against the same table made now (scripts/reference check).
#   awk -F'\t' -v name=NAME -v deps="FILES" [-v cases=case_tolerances.tsv] -f compare.awk tolerances.tsv REFERENCE NOW
# The tables are results.tsv (experiment case quantity value unit) or sweep.tsv (variant status
# PARAMETERS... experiment case quantity value unit). A row is named by its variant, case and quantity;
# the value cell is compared within its unit's tolerance (tolerances.tsv: |now - ref| <= abs_tol, or
# <= rel_tol x max(|now|, |ref|)), or within the case's own tolerance where case_tolerances.tsv names the
# reference, case and quantity (or "*" for the case's others; "none": any number), every other cell must be
# the same text. Each difference is printed as
#   NAME: [variant V,] case C, QUANTITY: REF UNIT in the reference, NOW now (change; tolerance)
# and then the files those figures depend on. With -v measure=1 it prints instead, for every value
# cell, "unit<TAB>|difference|<TAB>relative difference<TAB>where" (scripts/reference diff).
function abs(x) { return x < 0 ? -x : x }
function isnum(x) { return x ~ /^[-+]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][-+]?[0-9]+)?$/ }
function col(h, n, want,   i) { for (i = 1; i <= n; i++) if (h[i] == want) return i; return 0 }
# the tolerance of this reference's case and quantity in case_tolerances.tsv: its row's index, or 0
function case_row(c, q) { return ((name SUBSEP c SUBSEP q) in crow) ? crow[name SUBSEP c SUBSEP q] : \
                                 (((name SUBSEP c SUBSEP "*") in crow) ? crow[name SUBSEP c SUBSEP "*"] : 0) }
BEGIN {
    if (cases != "") while ((getline l < cases) > 0) {
        if (l ~ /^#/ || l ~ /^reference\t/ || l == "") continue
        split(l, t, "\t"); ncase++; crow[t[1] SUBSEP t[2] SUBSEP t[3]] = ncase; crel[ncase] = t[4]; cabs[ncase] = t[5]
    }
}
function key(f) { return (cv ? "variant " f[cv] ", " : "") "case " f[cc] ", " f[cq] }
FILENAME == ARGV[1] {
    if ($0 ~ /^#/ || $1 == "unit" || NF < 3) next
    rel[$1] = $2 + 0; absol[$1] = $3 + 0; known[$1] = 1; next
}
FNR == 1 {
    nh = split($0, h, "\t")
    if (FILENAME == ARGV[2]) { header = $0; cv = col(h, nh, "variant"); cc = col(h, nh, "case"); cq = col(h, nh, "quantity")
                               cval = col(h, nh, "value"); cu = col(h, nh, "unit") }
    else if ($0 != header) { print name ": the header is now \"" $0 "\", the reference's \"" header "\""; bad = 1; nextfile }
    next
}
FILENAME == ARGV[2] {
    split($0, f, "\t"); k = key(f); seen[k]++; k = k "#" seen[k]
    ref[k] = $0; order[++nref] = k; next
}
{
    n = split($0, f, "\t"); k = key(f); now_seen[k]++; k = k "#" now_seen[k]
    if (!(k in ref)) { report(key(f) ": a row the reference does not have: " $0); next }
    done_[k] = 1
    split(ref[k], r, "\t")
    for (i = 1; i <= n; i++) {
        if (i == cval && isnum(r[i]) && isnum(f[i])) {
            u = f[cu]; a = r[i] + 0; b = f[i] + 0; d = abs(b - a); m = abs(a) > abs(b) ? abs(a) : abs(b)
            if (measure) { printf("%s\t%.6g\t%.6g\t%s: %s\n", u, d, (m > 0 ? d / m : 0), name, key(f)); continue }
            cr = case_row(f[cc], f[cq])
            if (cr && crel[cr] == "none") continue
            if (!cr && !(u in known)) { report(key(f) ": unit '" u "' has no tolerance in tests/reference/tolerances.tsv"); continue }
            tr = cr ? crel[cr] + 0 : rel[u]; ta = cr ? cabs[cr] + 0 : absol[u]
            if (d <= ta || d <= tr * m) continue
            report(sprintf("%s: %s %s in the reference, %s %s now (%+.3g %s%s; tolerance %g relative or %g %s%s)", key(f), r[i], u, f[i], u,
                           b - a, u, a != 0 ? sprintf(", %+.3g%%", 100 * (b - a) / abs(a)) : "", tr, ta, u,
                           cr ? ", case_tolerances.tsv" : ""))
        } else if (r[i] != f[i] && !measure)
            report(key(f) ": column '" h[i] "' reads '" f[i] "', the reference's '" r[i] "'")
    }
}
function report(s) { bad = 1; if (++nbad <= 20) print name ": " s }
END {
    if (measure) exit 0
    for (j = 1; j <= nref; j++) if (!(order[j] in done_)) { k = order[j]; sub(/#[0-9]+$/, "", k); report(k ": in the reference, missing now") }
    if (nbad > 20) print name ": ... and " nbad - 20 " differences more"
    if (bad) print name ": these figures depend on:" deps
    exit bad
}
