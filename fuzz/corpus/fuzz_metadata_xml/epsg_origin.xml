<?xml version="1.0" encoding="utf-8"?>
<ModelMetadata version="1">
	<SRS>EPSG:32631</SRS>
	<SRSOrigin>431000,5411000,0</SRSOrigin>
	<Texture><ColorSource>Visible</ColorSource></Texture>
</ModelMetadata>
