"""The thesis' numbers (Leinan 2012), each written once: read from its tables packaged as CSV.

- :mod:`venosus.thesis.tables`: the packaged tables (verbatim copies of ``shared/spec/tables``)
- :mod:`venosus.thesis.chapter6`: Table 6.1 (isotropic wall fits of the IUV and DV samples)
- :mod:`venosus.thesis.chapter7`: Table 7.1 (fiber-dispersion fits of the UV with Wharton's jelly)
- :mod:`venosus.thesis.chapter8`: Tables 8.1-8.3 and Sec. 8.2.2 (:data:`INPUTS`) and Table 8.4

Every other module asks this package for a thesis value instead of typing it; field names carry the
table's unit, and :mod:`venosus.units` converts to SI.
"""

from venosus.thesis.chapter6 import RI_OVER_H, Table61Row, table_6_1
from venosus.thesis.chapter7 import Table71Row, table_7_1, table_7_1_row
from venosus.thesis.chapter8 import (INPUT_COLUMNS, INPUTS, OUTPUT_COLUMNS, BifurcationInputs, Material, Table84Row,
                                     case_inputs, measured_dv_shunt, table_8_4, table_8_4_row)

__all__ = ["INPUTS", "INPUT_COLUMNS", "OUTPUT_COLUMNS", "RI_OVER_H", "BifurcationInputs", "Material", "Table61Row",
           "Table71Row", "Table84Row", "case_inputs", "measured_dv_shunt", "table_6_1", "table_7_1", "table_7_1_row", "table_8_4", "table_8_4_row"]
