"""docs/figures/ is what `metachron plot results --out docs/figures` draws from the committed
data: the figures regenerate (PNG and SVG each), and what they drew (figures.json) equals the
committed one, so a figure cannot drift from results/ unnoticed."""
import json
import os
import shutil
import tempfile
import unittest

from metachron import paper_figures

REPO = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
RESULTS = os.path.join(REPO, "results")
FIGURES = os.path.join(REPO, "docs", "figures")


class PaperFiguresTest(unittest.TestCase):
    def test_figures_are_drawn_from_the_committed_data(self):
        out = tempfile.mkdtemp(prefix="metachron-figures-")
        try:
            written = paper_figures.plot_results(RESULTS, out)
            names = {os.path.relpath(p, out) for p in written}
            for fig in ("fig2_single_cilia", "fig4_rolling", "fig5a_10d_pair", "fig5b_crawl_by_pattern",
                        "fig6b_7/tip_paths", "fig6b_7/tip_x", "fig6b_7/friction"):
                for ext in ("png", "svg"):
                    self.assertIn(f"{fig}.{ext}", names)
                    self.assertTrue(os.path.isfile(os.path.join(FIGURES, f"{fig}.{ext}")), f"docs/figures/{fig}.{ext}")
            with open(os.path.join(out, "figures.json")) as f:
                drawn = json.load(f)
            with open(os.path.join(FIGURES, "figures.json")) as f:
                committed = json.load(f)
            self.assertEqual(drawn, committed, "docs/figures is stale: run `metachron plot results --out docs/figures`")
            # What Fig. 5b draws is the page's data: anti-6d's seeds from paper_checks.json.
            with open(os.path.join(RESULTS, "paper_checks.json")) as f:
                checks = json.load(f)
            fig5b = [c for c in checks["checks"] if c["id"] == "fig5b-fastest"][0]["groups"]
            self.assertEqual(drawn["fig5b_crawl_by_pattern"]["crawl-anti-6d"]["values"],
                             list(fig5b["crawl-anti-6d"].values()))
        finally:
            shutil.rmtree(out, ignore_errors=True)


if __name__ == "__main__":
    unittest.main(verbosity=2)
