"""Assemble docs/results.md from the topic sections in docs/parts/ (run after editing a part)."""
from pathlib import Path

HEAD = """# Results beside the published numbers

Each section gives our numbers next to those of the source thesis (../shared/REFERENCE.md),
with the device, the run time and an error measure, and says why they differ where they
do (missing input data, model assumptions). Nothing is tuned to match. Sections are kept
in `docs/parts/` and assembled with `python docs/assemble_results.py`.

"""
ORDER = ["results_dem.md", "results_materials.md", "results_surfaces.md", "results_sliding.md",
         "results_lubrication.md", "results_viewer.md", "results_sweeps.md"]

here = Path(__file__).resolve().parent
parts = [here / "parts" / n for n in ORDER if (here / "parts" / n).exists()]
parts += sorted(p for p in (here / "parts").glob("*.md") if p.name not in ORDER)
toc = "\n".join(f"- [{p.read_text().splitlines()[0].lstrip('# ').strip()}](#{p.stem})" for p in parts)
body = "\n\n".join(f'<a id="{p.stem}"></a>\n\n' + p.read_text().strip() for p in parts)
(here / "results.md").write_text(HEAD + toc + "\n\n" + body + "\n")
print(f"wrote {here / 'results.md'} from {len(parts)} parts")
