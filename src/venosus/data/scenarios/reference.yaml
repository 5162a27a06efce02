name: reference 36 weeks (Table 8.4 case 2)
description: The 36-week reference case of the thesis (Tables 8.1-8.3, Table 8.4 case 2), PA_IVC = 3 mmHg.
parameters: {thesis_case: 2}
