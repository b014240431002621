wcs_hcs: {translation: [0, -0.4, 0.57], rpy_deg: [-145, 0, 0]}
wcs_ocs: {translation: [0.01, 0.02, 0.0], rpy_deg: [0, 0, -20]}
gcs_tcs_0: {translation: [0.0, 0.0, 0.0], rpy_deg: [90, 0, 90]}
gcs_tcs_1: {translation: [0.0, 0.0, 0.01], rotation: [0, 0, -1, 1, 0, 0, 0, -1, 0]}
