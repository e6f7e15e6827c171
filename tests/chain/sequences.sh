# Sourced by the chain tests: the demonstrated sequence of a simulator truth.json and the edit
# distance between two CF sequences (one CF per line).
#   truth_sequence TRUTH.json        prints the demonstrated CFs, one per line
#   edit_distance "$a" "$b"          Levenshtein distance over lines

truth_sequence() {
  awk '/"sequence": \[/ { f = 1; next } f && /\]/ { exit }
       f { sub(/^ *"/, ""); sub(/",?[ \r]*$/, ""); print }' "$1"
}

edit_distance() {
  awk 'FNR == 1 { file++ } file == 1 { a[++n] = $0 } file == 2 { b[++m] = $0 }
    END { for (j = 0; j <= m; j++) d[0, j] = j
          for (i = 1; i <= n; i++) { d[i, 0] = i
            for (j = 1; j <= m; j++) { c = d[i-1, j-1] + (a[i] != b[j])
              if (d[i-1, j] + 1 < c) c = d[i-1, j] + 1
              if (d[i, j-1] + 1 < c) c = d[i, j-1] + 1
              d[i, j] = c } }
          print d[n, m] }' <(echo "$1") <(echo "$2")
}
