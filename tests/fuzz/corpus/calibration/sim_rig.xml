<?xml version="1.0"?>
<opencv_storage>
<image_width>640</image_width>
<image_height>480</image_height>
<M1 type_id="opencv-matrix"><rows>3</rows><cols>3</cols><dt>d</dt><data>800 0 319.5 0 800 239.5 0 0 1</data></M1>
<D1 type_id="opencv-matrix"><rows>1</rows><cols>5</cols><dt>d</dt><data>0 0 0 0 0</data></D1>
<M2 type_id="opencv-matrix"><rows>3</rows><cols>3</cols><dt>d</dt><data>800 0 319.5 0 800 239.5 0 0 1</data></M2>
<D2 type_id="opencv-matrix"><rows>1</rows><cols>5</cols><dt>d</dt><data>0 0 0 0 0</data></D2>
<R type_id="opencv-matrix"><rows>3</rows><cols>3</cols><dt>d</dt><data>0.99862953475457383 0 0.052335956242943828 0 1 0 -0.052335956242943828 0 0.99862953475457383</data></R>
<T type_id="opencv-matrix"><rows>3</rows><cols>1</cols><dt>d</dt><data>-0.089876658127911638 0 0.0047102360618649442</data></T>
</opencv_storage>
