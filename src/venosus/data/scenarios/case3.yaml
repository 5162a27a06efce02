name: IVC pulsation 4.5 mmHg (Table 8.4 case 3)
parameters: {PA_IVC_mmHg: 4.5, thesis_case: 3}
