name: IVC pulsation 3 mmHg (Table 8.4 case 2)
parameters: {PA_IVC_mmHg: 3.0, thesis_case: 2}
