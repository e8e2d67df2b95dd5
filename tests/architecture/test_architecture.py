#!/usr/bin/python3
"""tests/architecture: the tree keeps its dependency rules, and the checker
catches each kind of break (a deliberately wrong include or link, one at a
time, in a copy of the tree)."""
import os
import shutil
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import check_architecture as arch  # noqa: E402

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def copy_tree(dst):
    for top in ("common", "firmware", "hil_plant"):
        shutil.copytree(os.path.join(ROOT, top), os.path.join(dst, top),
                        ignore=shutil.ignore_patterns("*.dbc", "*.md", "*.ld", "*.S"))


class ArchitectureTest(unittest.TestCase):
    def test_tree_keeps_the_rules(self):
        self.assertEqual(arch.check(ROOT), [])

    def test_each_forbidden_dependency_is_reported(self):
        cases = [
            # (file, text appended, words the report must contain)
            ("hil_plant/process/plant_node.cpp", '#include "firmware/app/control_task.hpp"\n',
             ["plant_process may not include firmware/app/control_task.hpp"]),
            ("firmware/platform/linux/hil_firmware_main.cpp",
             '#include "hil_plant/run/run_log.hpp"\n',
             ["firmware_linux may not include hil_plant/run/run_log.hpp"]),
            ("common/control/spsd_controller.hpp", '#include "common/host/cli.hpp"\n',
             ["common_mcu may not include common/host/cli.hpp"]),
            ("common/protocol/messages.hpp", "#include <vector>\n",
             ["common_mcu (MCU-safe) may not include <vector>"]),
            ("firmware/app/control_task.hpp", '#include "common/config/scenario.hpp"\n',
             ["firmware_app may not include common/config/scenario.hpp"]),
            ("hil_plant/emulator/lockstep_plant.hpp", "#include <string>\n",
             ["<string> is hosted-only, but the MCU build reaches this file"]),
            ("firmware/platform/stm32/images/firmware_main.cpp",
             '#include "hil_plant/emulator/plant_emulator.hpp"\n',
             ["firmware_stm32 may not include hil_plant/emulator/plant_emulator.hpp"]),
            # The MCU-safe emulator: no host code, no hosted header, no host link.
            ("hil_plant/emulator/plant_port.hpp", '#include "common/config/scenario.hpp"\n',
             ["plant_emulator may not include common/config/scenario.hpp"]),
            ("hil_plant/emulator/run_metrics.hpp", "#include <vector>\n",
             ["plant_emulator (MCU-safe) may not include <vector>"]),
            ("hil_plant/emulator/CMakeLists.txt",
             "target_link_libraries(hil_plant_emulator INTERFACE hil_host)\n",
             ["hil_plant_emulator may not link hil_host"]),
            # model/ sits below control/ inside common/.
            ("common/model/actuator_model.hpp", '#include "common/control/types.hpp"\n',
             ["common/model may not include common/control/types.hpp"]),
            # Host records, the sweep and the header generator never include firmware code.
            ("hil_plant/run/run_log.cpp", '#include "firmware/app/control_task.hpp"\n',
             ["plant_run may not include firmware/app/control_task.hpp"]),
            ("hil_plant/sweep/sweep_table.cpp", '#include "firmware/app/control_task.hpp"\n',
             ["plant_sweep may not include firmware/app/control_task.hpp"]),
            ("hil_plant/mcu_header/scenario_header_main.cpp",
             '#include "firmware/app/control_task.hpp"\n',
             ["plant_mcu_header may not include firmware/app/control_task.hpp"]),
            # The design analysis is host-only: the MCU never reaches it.
            ("firmware/platform/stm32/images/sil_main.cpp",
             '#include "common/design/design_check.hpp"\n',
             ["firmware_stm32 may not include common/design/design_check.hpp"]),
            ("common/design/design_check.hpp", '#include "hil_plant/run/run_log.hpp"\n',
             ["common_design may not include hil_plant/run/run_log.hpp"]),
            # The host error type includes no other part; MCU-safe code never includes it.
            ("common/error/error.hpp", '#include "common/host/exit_codes.hpp"\n',
             ["common_error may not include common/host/exit_codes.hpp"]),
            ("firmware/app/control_task.hpp", '#include "common/error/error.hpp"\n',
             ["firmware_app may not include common/error/error.hpp"]),
            ("hil_plant/process/CMakeLists.txt",
             "target_link_libraries(hil_plant_node PUBLIC hil_firmware_app)\n",
             ["hil_plant_node may not link hil_firmware_app"]),
        ]
        for rel, text, expected in cases:
            with self.subTest(file=rel), tempfile.TemporaryDirectory() as tmp:
                copy_tree(tmp)
                self.assertEqual(arch.check(tmp), [], "the copy starts clean")
                with open(os.path.join(tmp, rel), "a", encoding="utf-8") as f:
                    f.write(text)
                problems = arch.check(tmp)
                self.assertTrue(problems, f"{rel}: the break was not reported")
                joined = "\n".join(problems)
                for words in expected:
                    self.assertIn(words, joined)
                self.assertIn(rel, joined)


if __name__ == "__main__":
    unittest.main(verbosity=2)
