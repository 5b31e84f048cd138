#!/usr/bin/env bash
# Sourced by the result scripts: writes a generated table into a README between two marker
# lines, keeping the text around it (a README without the markers is created with a title).
#
# Usage: readme_table README TITLE TABLE_FILE MARKER_NAME
#   the markers are "<!-- table: written by MARKER_NAME -->" and "<!-- end of table -->";
#   TABLE_FILE is removed afterwards.
readme_table() {
    local readme=$1 title=$2 table=$3 name=$4
    local begin="<!-- table: written by $name -->" end='<!-- end of table -->'
    if [[ -f "$readme" ]] && grep -qF "$begin" "$readme" && grep -qF "$end" "$readme"; then
        awk -v begin="$begin" -v end="$end" -v table="$table" '
            $0 == begin { print; while ((getline line < table) > 0) print line; skip = 1; next }
            $0 == end { skip = 0 }
            !skip { print }' "$readme" > "$readme.tmp"
    else
        { echo "# $title"; echo; echo "$begin"; cat "$table"; echo "$end"; } > "$readme.tmp"
    fi
    mv "$readme.tmp" "$readme"
    rm "$table"
}
