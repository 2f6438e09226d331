"""deploy/bench/liggghts_compare.py compares crater with LIGGGHTS only on the same bed. A bed
settled with another contact law or grain modulus than the spec's is relaxed again by
crater-solve before the impact (impact_run.cpp's needs_relaxation), which LIGGGHTS, reading the
bed file, cannot do: so `check-bed` must refuse exactly the beds crater relaxes, and `report`
must refuse a crater run that relaxed its bed (issue 27: the `epsd` and `none` rows of
docs/model.md's first look were such runs, on a bed settled with epsd3).

Here a small bed (≈ 470 grains) is settled with epsd3; crater-solve strikes it under specs that
change one field each, and check-bed's verdict is compared with crater's own
(summary.json's model.bed_relaxed_to_model). Then the rule's cases crater's run does not need:
a bed without a recorded law, the spec's defaults and camelCase, and the modulus with
model.stiffness_scale."""
import copy
import json
import pathlib
import subprocess
import sys
import tempfile

from crater_test_support import CraterTestCase, run_tests

BED_LAW = {"rolling": "epsd3", "rolling_viscous_damping": 0.3}


def small_scene(source):
    spec = json.loads((source / "deploy" / "scenes" / "tiny.json").read_text())
    for c in spec["size_distribution"]:
        c["count"] = max(1, c["count"] // 10)
    spec["container"] = {"diameter": 0.03, "height": 0.06}
    spec["contact_law"] = dict(BED_LAW)
    spec["stop"].update({"max_time": 2e-4, "rest_duration": 2e-4})
    return spec


class LiggghtsCompareBedTest(CraterTestCase):
    def run_cmd(self, args):
        return subprocess.run(args, capture_output=True, text=True, timeout=600)

    def test_refuses_the_beds_crater_relaxes(self):
        source, binary = pathlib.Path(self.source_dir), pathlib.Path(self.binary_dir)
        solver = str(binary / "solver" / "crater-solve")
        script = str(source / "deploy" / "bench" / "liggghts_compare.py")
        base = small_scene(source)
        with tempfile.TemporaryDirectory() as tmp:
            tmp = pathlib.Path(tmp)
            (tmp / "bed.json").write_text(json.dumps(base))
            proc = self.run_cmd([solver, "--spec", str(tmp / "bed.json"), "--out", str(tmp / "bed"),
                                 "--bed-only"])
            self.assertEqual(proc.returncode, 0, proc.stderr[-2000:])
            bed = tmp / "bed" / "bed.h5"
            # (name, contact_law of the impact's spec, relaxed by crater?)
            cases = [("same law", dict(BED_LAW), False),
                     ("epsd, the same law in epsd3's k_s", {"rolling": "epsd", "rolling_viscous_damping": 0.3}, True),
                     ("none", {"rolling": "none"}, True),
                     ("another eta_r", {"rolling": "epsd3", "rolling_viscous_damping": 0.2}, True),
                     ("another tangential form", dict(BED_LAW, tangential="lammps"), True)]
            for k, (name, law, relaxed) in enumerate(cases):
                spec = copy.deepcopy(base)
                spec["contact_law"] = law
                path = tmp / f"impact-{k}.json"
                path.write_text(json.dumps(spec))
                check = self.run_cmd([sys.executable, script, "check-bed", "--bed", str(bed),
                                      "--spec", str(path)])
                self.expect((check.returncode != 0) == relaxed,
                            f"{name}: check-bed exit {check.returncode} "
                            f"({'refused' if relaxed else 'accepted'} expected) {check.stderr.strip()[-300:]}")
                if relaxed:
                    self.expect("settled with contact_law." in check.stderr,
                                f"{name}: the refusal names the field ({check.stderr.strip()[-300:]})")
                run = tmp / f"run-{k}"
                proc = self.run_cmd([solver, "--spec", str(path), "--out", str(run), "--bed", str(bed)])
                self.assertEqual(proc.returncode, 0, proc.stderr[-2000:])
                summary = json.loads((run / "summary.json").read_text())
                self.expect(summary["model"]["bed_relaxed_to_model"] == relaxed,
                            f"{name}: crater-solve relaxed the bed: {summary['model']['bed_relaxed_to_model']}"
                            f" (check-bed's rule says {relaxed})")
                report = self.run_cmd([sys.executable, script, "report", "--crater", str(run),
                                       "--liggghts", str(tmp / "no-liggghts-run"), "--bed", str(bed)])
                if relaxed:
                    self.expect(report.returncode != 0 and "relaxed the bed" in report.stderr,
                                f"{name}: report refuses the relaxed run (exit {report.returncode}: "
                                f"{report.stderr.strip()[-300:]})")
                else:
                    # It goes on to the LIGGGHTS run, which this test does not have.
                    self.expect("relaxed the bed" not in report.stderr,
                                f"{name}: report does not call the run relaxed")

    def test_rule_cases(self):
        sys.path.insert(0, str(pathlib.Path(self.source_dir) / "deploy" / "bench"))
        from liggghts_compare import bed_mismatches

        grain = {"youngs_modulus": 1e7}
        recorded = {"materials": {"grain": grain},
                    "contact_law": {"rolling": "epsd2", "tangential": "liggghts",
                                    "rolling_stiffness_factor": 2.25, "rolling_viscous_damping": 0}}
        spec = {"materials": {"grain": {"youngs_modulus": 1e8}}, "model": {"stiffness_scale": 0.1}}
        self.expect(bed_mismatches(recorded, spec) == [],
                    "a bed of the default law and the scaled modulus matches a spec that gives neither law nor scaled modulus")
        self.expect(len(bed_mismatches(recorded, {"materials": {"grain": {"youngs_modulus": 1e8}}})) == 1,
                    "the grain modulus without model.stiffness_scale differs")
        unrecorded = {"materials": {"grain": grain}}
        self.expect(len(bed_mismatches(unrecorded, spec)) == 2,
                    "a bed without a recorded law was settled with angle_spring and lammps")
        camel = dict(spec, contact_law={"rolling": "epsd3", "rollingViscousDamping": 0.3})
        mismatches = bed_mismatches(dict(recorded, contact_law=BED_LAW), camel)
        self.expect(mismatches == [], f"the spec's camelCase fields are read ({mismatches})")


if __name__ == "__main__":
    run_tests()
