name: IVC pulsation 1.5 mmHg (Table 8.4 case 1)
parameters: {PA_IVC_mmHg: 1.5, thesis_case: 1}
