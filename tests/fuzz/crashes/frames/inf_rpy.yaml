wcs_hcs: {translation: [0, 0, 0], rpy_deg: [.inf, 0, 0]}
