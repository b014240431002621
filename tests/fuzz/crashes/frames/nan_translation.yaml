wcs_hcs: {translation: [.nan, 0, 0], rpy_deg: [0, 0, 0]}
