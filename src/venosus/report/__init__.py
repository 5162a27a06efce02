"""The report of a fetal run: summary.json, histories.csv, figures and a self-contained report.html.

- :mod:`venosus.report.write`: :func:`~venosus.report.write.write_outputs`, every file of a run
- :mod:`venosus.report.data`: the comparison with thesis Table 8.4 and the derived numbers
- :mod:`venosus.report.tables`, :mod:`venosus.report.html`: the HTML tables and page
- :mod:`venosus.report.plots`: the figures
"""
