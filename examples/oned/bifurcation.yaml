# Thesis Table 9.1 / Sec. 9.3: bifurcation test after Xiu and Sherwin (SI units).
blood: {density: 1000.0, viscosity: 0.0, profile: flat}      # or profile: {power_law: 9}
solver: {cfl: 0.95, t_end: 0.8}
vessels:
  - {name: v1, length: 0.2, nodes: 401, area: 78.5e-6, wall: {laplace: {beta: 324.97e3}}}
  - {name: v2, length: 0.2, nodes: 401, area: 13.1e-6, wall: {laplace: {beta: 796.02e3}}}
  - {name: v3, length: 0.2, nodes: 401, area: 13.1e-6, wall: {laplace: {beta: 796.02e3}}}
junctions:
  - [v1.outlet, v2.inlet, v3.inlet]
boundaries:
  v1.inlet: {inflow: {gaussian: {peak: 3.925e-7, t0: 0.05, sigma: 0.01}}}
  v2.outlet: {reflection: 0.0}
  v3.outlet: {reflection: 1.0}
probes: {S1: v1@0.5, S2: v2@0.5, S3: v3@0.5}
